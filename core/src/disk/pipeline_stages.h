// The disk pipeline's stages share what every stage needs (PipelineContext);
// disk_pipeline.cc runs them in order, correction_stage.cc holds SPEC 1.8.
#pragma once

#include <opencv2/core.hpp>

#include "limbus/disk/disk_pipeline.h"

namespace limbus::internal {

// What every stage needs: the nominal geometry and the body the limb belongs to.
struct PipelineContext {
  const cv::Mat& image;
  const ImageMetadata& meta;
  const DiskPipelineOptions& options;
  const ImagingGeometry& geometry;
  BodyEllipsoid apparent;  // raised by the limb height
  Eigen::Vector3d p0;      // satellite in ECEF, m
};

// Pixel size at the limb in metres on the plane: spacing of neighbouring pixels' aux points.
double PixelSizeAtLimb_m(const PipelineContext& ctx, const ReferenceEllipse& ref);

// 1.8: the corrections, the estimate with its priors, control points and the
// polynomial, then the quality checks (correction_stage.cc).
void CorrectionStage(const PipelineContext& ctx, DiskReport* report);

}  // namespace limbus::internal
