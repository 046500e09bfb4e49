// limbus/jobs/landmark_job.h -- the landmark measurement of one image as a
// user runs it (issue 41): the GSHHG shorelines of the image's footprint
// (io/shorelines.h), its chips and their attitude solution
// (landmarks/), and, beside a limb estimate, the two fused. `limbus disk
// --measure` and `limbus landmarks` run it.
#pragma once

#include <string>

#include "limbus/disk/correction_estimate.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/landmarks/landmark_solution.h"

namespace limbus {

// The landmarks' priors from the disk pipeline's (its pointing and yaw 3-sigma).
LandmarkPriors LandmarkPriorsFrom(const DiskPipelineOptions& options);

// Reads the shorelines, measures the chips and solves. InputError when the
// image does not match the metadata or GSHHG is missing.
LandmarkReport MeasureLandmarks(const cv::Mat& image, const ImageMetadata& metadata, const LandmarkOptions& options,
                                const LandmarkPriors& priors);

// Fuses `limb` (the disk pipeline's estimate) into report->fused as
// report->measure says (kLandmarks: the limb's pitch, roll and yaw are not
// used) and keeps it in report->limb.
void FuseWithLimb(const CorrectionEstimate& limb, const LandmarkPriors& priors, LandmarkReport* report);

// What measures the corrections when the caller does not say: both for a
// product with its own navigation (its limb is usually masked), the limb for
// a PNG/TIFF with a sidecar (a simulated image, whose Earth has no GSHHG
// coasts); `why` says which and why.
Measure DefaultMeasure(bool product_navigation, std::string* why);

}  // namespace limbus
