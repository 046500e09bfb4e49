// limbus/io/landmark_files.h -- the files of a landmark measurement (issue
// 41): the chips CSV (one row per chip, every flag) and the report's
// "landmarks" block, inside a disk report (DiskReportToJson) or on its own
// ("limbus-landmarks-report", from `limbus landmarks`). docs/report.md names
// every key.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "limbus/io/image_input.h"
#include "limbus/landmarks/landmark_solution.h"

namespace limbus {

// lon_deg,lat_deg,column,line,normal_column,normal_line,shift_column_px,shift_line_px,shift_across_px,
// sigma_across_px,shift_along_px,sigma_along_px,contrast,snr,blur_px,fit_r2,correlation,length_px,pixels,
// island,level,flag (NaN where a chip was not fitted; sigma_along_px NaN where the chip does not measure it).
std::string ChipsCsv(const std::vector<LandmarkChip>& chips);
// That file read back (the view draws a report's chips from it): the
// position, normal, shift, length, island, level and flag of each chip (the
// quality numbers are not kept); InputError naming the file, the line and the
// column otherwise (a regular file within kMaxTextFileBytes, its header as
// ChipsCsv writes it).
std::vector<LandmarkChip> ReadChipsCsv(const std::filesystem::path& path);

// The report of `limbus landmarks`: the image, its source, the landmark block
// (with the solution as the corrections) and the chips file's name.
std::string LandmarkReportToJson(const LandmarkReport& report, const ImageMetadata& metadata,
                                 const std::string& image_path, const std::string& chips_path,
                                 const ImageInput* source);

// What `limbus disk` and `limbus landmarks` print about the landmarks.
std::vector<std::string> LandmarkTextLines(const LandmarkReport& report);
// Beside a limb: "determined by: pitch landmarks, roll both, ...; limb and landmarks consistent (chi2 ...)".
std::string DeterminedByLine(const LandmarkReport& report);

}  // namespace limbus
