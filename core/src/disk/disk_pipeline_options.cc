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
  auto fail = [](const std::string& field, const std::string& expected, double value) {
    std::ostringstream msg;
    msg << "disk pipeline option '" << field << "': expected " << expected << ", got " << value;
    throw InputError(msg.str());
  };
  auto in = [&](const char* field, double v, double lo, double hi, const char* unit) {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream range;
      range << "a number in [" << lo << ", " << hi << "]" << unit;
      fail(field, range.str(), v);
    }
  };
  in("min_local_contrast", min_local_contrast, 0.0, 1.0, "");
  if (!(apriori_pointing_rad > 0.0 && apriori_pointing_rad <= 0.1))
    fail("apriori_pointing_rad", "a number in (0, 0.1] rad", apriori_pointing_rad);
  in("distance_uncertainty_m", distance_uncertainty_m, 0.0, 1e7, " m");
  in("neighbourhood_px", neighbourhood_px, 3.0, 1000.0, " px");
  in("fourier_terms", fourier_terms, 1, 20, "");
  in("fourier_passes", fourier_passes, 0, 20, "");
  in("limb_height_m", limb_height_m, 0.0, 200e3, " m");
  in("limb_band_margin_m", limb_band_margin_m, 0.0, 1e6, " m");
  if (!(segmentation_epsilon >= 0.0 && segmentation_epsilon < 0.5))
    fail("segmentation_epsilon", "a share in [0, 0.5)", segmentation_epsilon);
  in("min_coverage_for_tilt_rad", min_coverage_for_tilt_rad, 0.0, 2 * kPi, " rad");
  if (!(apriori_yaw_rad > 0.0 && apriori_yaw_rad <= 0.1))
    fail("apriori_yaw_rad", "a number in (0, 0.1] rad", apriori_yaw_rad);
  if (!(scale_epsilon_sigma > 0.0 && scale_epsilon_sigma <= 0.1))
    fail("scale_epsilon_sigma", "a number in (0, 0.1]", scale_epsilon_sigma);
  if (!std::isnan(edge_radial_sigma_px)) in("edge_radial_sigma_px", edge_radial_sigma_px, 0.0, 10.0, " px");
  if (!std::isnan(limb_height_prior_mean_m))
    in("limb_height_prior_mean_m", limb_height_prior_mean_m, -10e3, 100e3, " m");
  if (!std::isnan(limb_height_prior_sigma_m) &&
      !(limb_height_prior_sigma_m > 0.0 && limb_height_prior_sigma_m <= 100e3))
    fail("limb_height_prior_sigma_m", "a number in (0, 100000] m", limb_height_prior_sigma_m);
  if (estimate == SizeParameter::kNuisance) fail("estimate", "altitude or limb-height", 0);
  in("max_limb_solar_zenith_rad", max_limb_solar_zenith_rad, 0.0, kPi, " rad");
  in("polynomial_degree", polynomial_degree, 1, 5, "");
  in("min_lit_share", min_lit_share, 0.0, 1.0, "");
  in("min_points", min_points, 6, 1e7, "");
}

std::string ToString(LocalLevel level) { return NameOf(kLocalLevelNames, level); }
std::vector<std::pair<std::string, LocalLevel>> LocalLevelNames() { return NamesOf(kLocalLevelNames); }

}  // namespace limbus
