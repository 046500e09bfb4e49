#include "limbus/jobs/landmark_job.h"

#include <chrono>

#include "limbus/io/shorelines.h"

namespace limbus {

LandmarkPriors LandmarkPriorsFrom(const DiskPipelineOptions& options) {
  LandmarkPriors priors;
  priors.pointing_sigma_rad = options.apriori_pointing_rad / 3.0;
  priors.yaw_sigma_rad = options.apriori_yaw_rad / 3.0;
  return priors;
}

LandmarkReport MeasureLandmarks(const cv::Mat& image, const ImageMetadata& metadata, const LandmarkOptions& options,
                                const LandmarkPriors& priors) {
  const auto start = std::chrono::steady_clock::now();
  LandmarkReport report;
  ShorelineQuery query;
  query.box_deg = GeographicFootprintDeg(metadata);
  report.shorelines = ShorelineSourceDescription(query.resolution);
  std::vector<Shoreline> shores;
  if (query.box_deg[0] <= query.box_deg[1]) shores = ReadShorelines(query);
  report.shorelines_read = static_cast<int>(shores.size());
  report.chips = MeasureLandmarkChips(image, metadata, shores, options);
  report.solution = SolveLandmarkAttitude(&report.chips, metadata, priors);
  report.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return report;
}

void FuseWithLimb(const CorrectionEstimate& limb, const LandmarkPriors& priors, LandmarkReport* report) {
  report->limb = limb;
  CorrectionEstimate used = limb;
  if (report->measure == Measure::kLandmarks)
    for (size_t k = 0; k < 3; ++k)
      if (used.status[k] == ParameterStatus::kEstimated) used.status[k] = ParameterStatus::kPrior;
  report->fused = FuseLimbAndLandmarks(used, report->solution, priors);
  if (report->measure == Measure::kLandmarks)  // the limb's pitch, roll and yaw are not reported as the result
    for (size_t k = 0; k < 3; ++k)
      if (report->fused.determined_by[k] == DeterminedBy::kPrior) {
        report->fused.estimate.value[k] = report->solution.value_arcsec[k];
        report->fused.estimate.sigma[k] = report->solution.sigma_arcsec[k];
        report->fused.estimate.status[k] = ParameterStatus::kPrior;
      }
}

Measure DefaultMeasure(bool product_navigation, std::string* why) {
  *why = product_navigation ? "default: a product with its own navigation (its limb is usually masked)"
                            : "default: a PNG/TIFF with a sidecar (a simulated Earth has no GSHHG coasts)";
  return product_navigation ? Measure::kBoth : Measure::kLimb;
}

}  // namespace limbus
