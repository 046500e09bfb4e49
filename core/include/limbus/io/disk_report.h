// limbus/io/disk_report.h -- the files of a disk result, written and read.
//
// The report JSON ("limbus-disk-report", version 1) and the points CSV
// (column,line,aux_x_m,aux_y_m,flag,residual_m: one row per edge point, every
// flag). Both are written here and read back here: the viewer and other tools
// read them through DiskReportSummary and ReadPointsCsv, never by hand.
#pragma once

#include <array>
#include <filesystem>
#include <istream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "limbus/io/metadata.h"
#include "limbus/landmarks/landmark_solution.h"

namespace limbus {

// `source`, when given, adds the report's "source" block: the format, the
// files read and where each navigation value came from; `landmarks` the
// "landmarks" block (the report's corrections are then the fused ones:
// io/landmark_files.h, jobs/landmark_job.h).
std::string DiskReportToJson(const DiskReport& report, const ImageMetadata& metadata,
                             const DiskPipelineOptions& options, const std::string& image_path,
                             const std::string& points_path = "", const ImageInput* source = nullptr,
                             const LandmarkReport* landmarks = nullptr, const std::string& chips_path = "");
void WritePointsCsv(const DiskReport& report, const std::filesystem::path& path);
std::string PointsCsv(const DiskReport& report);  // the text WritePointsCsv writes

// One row of the points CSV as read back (aux_m and residual_m as written).
std::vector<EdgePointRecord> ReadPointsCsv(const std::filesystem::path& path);
// The same from a stream; `source` names it in messages.
std::vector<EdgePointRecord> ParsePointsCsv(std::istream& csv, const std::string& source);

// What a report says that a reader shows: the image and points it names, the
// fit, the counts, the corrections and the image-space ellipses.
struct DiskReportSummary {
  std::string image_path;                // as written (relative to the working directory of limbus disk)
  std::vector<std::string> image_files;  // every file of the image (HRIT segments, prologue); image_path first
  std::string source_format;             // e.g. "JMA HRIT"; "PNG/TIFF" for a report without a source block
  std::string source_channel;            // the channel read (source.channel), empty for PNG/TIFF
  std::string source_platform;           // the satellite as the file names it (source.platform), else empty
  std::string source_instrument;         // the imager the file implies (source.instrument), else empty
  std::string source_slot_utc;           // the slot it is filed under (source.slot_utc, ISO 8601), else empty
  std::optional<UtcTime> image_utc;      // the image's time (a report before it was written has none)
  std::string points_path;               // empty when the report names none
  std::string fit_method, edge_mode;
  bool tilt_fixed = false;
  long long points_found = 0, points_kept = 0;
  double rms_residual_m = 0.0;
  Corrections corrections;  // pitch, roll, yaw, altitude, scale epsilon and the centre shift
  // In kCorrectionNames order (pitch, roll, yaw, altitude, epsilon, limb height): 1-sigma and status
  // ("estimated", "prior", "fixed"; "unknown" in a report without them).
  std::array<double, 6> sigma{};
  std::array<std::string, 6> status{"unknown", "unknown", "unknown", "unknown", "unknown", "unknown"};
  // The priors' means and sigmas, same order and units (NaN in a report without them).
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 6> prior_mean{kUnknown, kUnknown, kUnknown, kUnknown, kUnknown, kUnknown};
  std::array<double, 6> prior_sigma{kUnknown, kUnknown, kUnknown, kUnknown, kUnknown, kUnknown};
  double limb_height_m = 0.0;
  bool quality_ok = true;
  std::vector<std::string> quality_errors, quality_warnings;
  std::string edge = "limb";
  double coverage_deg = 360.0;  // position angle the kept points cover
  // The report's inr block: the Earth's shift east and north (px, its sigma, km, urad); NaN when it has none.
  std::array<double, 4> inr_east{kUnknown, kUnknown, kUnknown, kUnknown},
      inr_north{kUnknown, kUnknown, kUnknown, kUnknown};
  Ellipse fitted_image_px, reference_image_px;
  std::optional<Ellipse> geometric_fit_image_px;  // the residuals' ellipse; none in an older report
  // The limbs as curves (DiskReport's, limb_curves_image); empty in an older report.
  std::vector<Eigen::Vector2d> estimate_limb_px, geometric_fit_limb_px, reference_limb_px;
  ImageOrientation orientation;  // up/right for a report written before the key existed
};

// `source`: what was read (its format, files and channel); without it, a PNG/TIFF.
// `navigation`: the nominal navigation the report measured against, for the
// INR shift (NaN without it).
DiskReportSummary SummariseDiskReport(const DiskReport& report, const DiskPipelineOptions& options,
                                      const std::string& image_path, const std::string& points_path = "",
                                      const ImageInput* source = nullptr, const ImageMetadata* navigation = nullptr);
// The report JSON's text; InputError naming `source` and the field otherwise.
DiskReportSummary ParseDiskReport(const std::string& json_text, const std::string& source);

// Each correction with its 1-sigma, or why it is not estimated ("yaw: not
// estimable from this arc (70 deg of limb): 2.09" +- 600.11" (prior 0.00" +-
// 600.00")"), then the
// quality errors and warnings. What limbus disk prints and the view shows.
std::vector<std::string> EstimateTextLines(const DiskReportSummary& summary);
// The verdict an analyst reads first: "VERDICT: MEASURED (pitch, roll,
// yaw): the Earth lies 0.35 +- 0.11 px (1.05 km) south and 0.58 +- 0.05 px
// (1.74 km) west of the nominal navigation", PARTLY MEASURED (which), NOT
// MEASURED (why: a masked edge, too few points, an arc too short) or
// IMPLAUSIBLE (the first quality error); NOT KNOWN for a report older than
// the statuses. Measured means pitch and roll estimated; the shift is the
// report's INR block at the sub-satellite point.
std::string VerdictLine(const DiskReportSummary& summary);
// Whether the Earth's shift was measured (pitch or roll estimated, or a report without statuses).
bool ShiftMeasured(const DiskReportSummary& summary);
// The lines of text a view shows for a result (fit, corrections, counts).
std::vector<std::string> CorrectionTextLines(const DiskReportSummary& summary);

}  // namespace limbus
