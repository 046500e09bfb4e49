// The disk pipeline's options: their checks and names.
#include <cmath>
#include <sstream>

#include "limbus/common/enum_names.h"
#include "limbus/disk/disk_pipeline.h"

namespace limbus {
namespace {

constexpr EnumName<LocalLevel> kLocalLevelNames[] = {
    {"visible", LocalLevel::kVisibleOnly}, {"always", LocalLevel::kAlways}, {"never", LocalLevel::kNever}};

}  // namespace

void DiskPipelineOptions::Check() const {
  namespace r = disk_option_ranges;
  auto in = [](const OptionRange& range, double v) {
    if (range.Contains(v)) return;
    std::ostringstream msg;
    msg << "disk pipeline option '" << range.field << "': expected " << range.Text() << ", got " << v;
    throw InputError(msg.str());
  };
  in(r::kMinLocalContrast, min_local_contrast);
  in(r::kAprioriPointing, apriori_pointing_rad);
  in(r::kDistanceUncertainty, distance_uncertainty_m);
  in(r::kNeighbourhood, neighbourhood_px);
  in(r::kFourierTerms, fourier_terms);
  in(r::kFourierPasses, fourier_passes);
  in(r::kLimbHeight, limb_height_m);
  in(r::kLimbBandMargin, limb_band_margin_m);
  in(r::kSegmentationEpsilon, segmentation_epsilon);
  in(r::kMinCoverageForTilt, min_coverage_for_tilt_rad);
  in(r::kAprioriYaw, apriori_yaw_rad);
  in(r::kScaleEpsilonSigma, scale_epsilon_sigma);
  if (!std::isnan(edge_radial_sigma_px)) in(r::kEdgeRadialSigma, edge_radial_sigma_px);
  if (!std::isnan(limb_height_prior_mean_m)) in(r::kLimbHeightPriorMean, limb_height_prior_mean_m);
  if (!std::isnan(limb_height_prior_sigma_m)) in(r::kLimbHeightPriorSigma, limb_height_prior_sigma_m);
  if (estimate == SizeParameter::kNuisance)
    throw InputError("disk pipeline option 'estimate': expected altitude or limb-height, got nuisance");
  in(r::kMaxLimbSolarZenith, max_limb_solar_zenith_rad);
  in(r::kPolynomialDegree, polynomial_degree);
  in(r::kMinLitShare, min_lit_share);
  in(r::kMinPoints, min_points);
}

std::string ToString(LocalLevel level) { return NameOf(kLocalLevelNames, level); }
std::vector<std::pair<std::string, LocalLevel>> LocalLevelNames() { return NamesOf(kLocalLevelNames); }

}  // namespace limbus
