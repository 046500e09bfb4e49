#include "limbus/io/landmark_files.h"

#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

#include "io/landmarks_json.h"
#include "io/number_text.h"
#include "limbus/io/limits.h"
#include "limbus/version.h"

namespace limbus {

namespace internal {

nlohmann::ordered_json LandmarksJson(const LandmarkReport& r, const std::string& chips_path, bool with_limb) {
  nlohmann::ordered_json j;
  const LandmarkSolution& s = r.solution;
  j["measure"] = ToString(r.measure);
  j["shorelines"] = r.shorelines;
  j["shorelines_read"] = r.shorelines_read;
  if (!chips_path.empty()) j["chips_file"] = chips_path;
  nlohmann::ordered_json chips;
  chips["total"] = r.chips.size();
  std::map<ChipFlag, long long> count;
  for (const LandmarkChip& c : r.chips) ++count[c.flag];
  for (int f = 0; f < kChipFlagCount; ++f) chips[ToString(static_cast<ChipFlag>(f))] = count[static_cast<ChipFlag>(f)];
  j["chips"] = chips;
  j["measured"] = s.measured;
  if (!s.measured) j["why"] = s.why;
  nlohmann::ordered_json solution;
  for (size_t k = 0; k < 3; ++k) {
    nlohmann::ordered_json one = {{"value", s.value_arcsec[k]},
                                  {"sigma", s.sigma_arcsec[k]},
                                  {"status", ToString(s.status[k])},
                                  {"prior_sigma", s.prior_sigma_arcsec[k]}};
    if (s.status[k] != ParameterStatus::kEstimated) one["why"] = s.not_determined_why[k];
    solution[kCorrectionNames[k]] = one;
  }
  j["solution"] = solution;
  j["chi2_per_dof"] = s.chi2_per_dof;
  j["birge_ratio"] = s.birge_ratio;
  j["rms_across_px"] = s.rms_across_px;
  if (!s.warning.empty()) j["warning"] = s.warning;
  j["time_ms"] = r.time_ms;
  if (!with_limb) return j;
  nlohmann::ordered_json limb, by;
  for (size_t k = 0; k < 6; ++k) {
    limb[kCorrectionNames[k]] = {
        {"value", r.limb.value[k]}, {"sigma", r.limb.sigma[k]}, {"status", ToString(r.limb.status[k])}};
    by[kCorrectionNames[k]] = ToString(r.fused.determined_by[k]);
  }
  j["limb_only"] = limb;
  j["determined_by"] = by;
  j["consistency"] = {{"chi2", r.fused.consistency_chi2},
                      {"dof", r.fused.consistency_dof},
                      {"p", r.fused.consistency_p},
                      {"consistent", r.fused.consistent}};
  return j;
}

}  // namespace internal

std::string ChipsCsv(const std::vector<LandmarkChip>& chips) {
  std::ostringstream out;
  out << "lon_deg,lat_deg,column,line,normal_column,normal_line,shift_column_px,shift_line_px,shift_across_px,"
         "sigma_across_px,shift_along_px,sigma_along_px,contrast,snr,blur_px,fit_r2,correlation,length_px,pixels,"
         "island,level,flag\n"
      << std::setprecision(8);
  for (const LandmarkChip& c : chips) {
    const bool fitted = c.shift_px.allFinite();
    const double nan = LandmarkChip::kNaN;
    out << c.lon_lat_deg.x() << ',' << c.lon_lat_deg.y() << ',' << c.centre_px.x() << ',' << c.centre_px.y() << ','
        << c.normal_px.x() << ',' << c.normal_px.y() << ',' << c.shift_px.x() << ',' << c.shift_px.y() << ','
        << (fitted ? c.ShiftAcrossPx() : nan) << ',' << (fitted ? c.SigmaAcrossPx() : nan) << ','
        << (fitted ? c.ShiftAlongPx() : nan) << ',' << (fitted ? c.SigmaAlongPx() : nan) << ',' << c.contrast << ','
        << c.snr << ',' << c.blur_px << ',' << c.fit_r2 << ',' << c.correlation << ',' << c.length_px << ',' << c.pixels
        << ',' << (c.island ? 1 : 0) << ',' << c.level << ',' << ToString(c.flag) << '\n';
  }
  return out.str();
}

namespace {

std::optional<ChipFlag> ChipFlagOf(const std::string& name) {
  for (int k = 0; k < kChipFlagCount; ++k)
    if (ToString(static_cast<ChipFlag>(k)) == name) return static_cast<ChipFlag>(k);
  return std::nullopt;
}

// One row of the chips CSV (22 cells) as the view needs it.
LandmarkChip ChipFromRow(const std::vector<std::string>& cells, const std::string& where) {
  using internal::CsvNumber;
  const auto number = [&](size_t i, const char* column, bool nan_allowed) {
    return CsvNumber(cells[i], where, column, nan_allowed);
  };
  LandmarkChip c;
  c.lon_lat_deg = {number(0, "lon_deg", false), number(1, "lat_deg", false)};
  c.centre_px = {number(2, "column", false), number(3, "line", false)};
  c.normal_px = {number(4, "normal_column", true), number(5, "normal_line", true)};
  c.shift_px = {number(6, "shift_column_px", true), number(7, "shift_line_px", true)};
  c.length_px = number(17, "length_px", true);
  c.island = cells[19] == "1";
  c.level = static_cast<int>(number(20, "level", false));
  const std::optional<ChipFlag> flag = ChipFlagOf(cells[21]);
  if (!flag)
    throw InputError(where + ": column 'flag': expected accepted, masked, night, ... (docs/report.md), got \"" +
                     cells[21] + "\"");
  c.flag = *flag;
  if (std::abs(c.lon_lat_deg.x()) > 360.0 || std::abs(c.lon_lat_deg.y()) > 90.0)
    throw InputError(where + ": columns 'lon_deg', 'lat_deg': expected a longitude and a latitude in degrees");
  return c;
}

}  // namespace

std::vector<LandmarkChip> ReadChipsCsv(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path, "chips file");  // a regular file, bounded: limbus/io/limits.h
  std::istringstream csv(text);
  std::string line;
  std::getline(csv, line);
  const std::string header = ChipsCsv({});
  if (line + "\n" != header)
    throw InputError(path.string() + ": line 1: expected the chips file's header " + header.substr(0, 40) +
                     "... (limbus disk --chips)");
  std::vector<LandmarkChip> out;
  for (long long number = 2; std::getline(csv, line); ++number) {
    const std::string where = path.string() + ": line " + std::to_string(number);
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (cells.size() != 22)
      throw InputError(where + ": expected 22 comma-separated cells, got " + std::to_string(cells.size()));
    out.push_back(ChipFromRow(cells, where));
  }
  return out;
}

std::string LandmarkReportToJson(const LandmarkReport& report, const ImageMetadata& metadata,
                                 const std::string& image_path, const std::string& chips_path,
                                 const ImageInput* source) {
  nlohmann::ordered_json j;
  j["format"] = "limbus-landmarks-report";
  j["version"] = 1;
  j["limbus_version"] = Version();
  j["image"] = image_path;
  j["image_utc"] = metadata.utc.ToIso8601();
  j["metadata"] = metadata.source;
  if (source) {
    j["source"] = {{"format", source->format}, {"files", source->files}, {"notes", source->notes}};
    if (!source->channel.empty()) j["source"]["channel"] = source->channel;
  }
  j["landmarks"] = internal::LandmarksJson(report, chips_path, false);
  return j.dump(2) + "\n";
}

std::vector<std::string> LandmarkTextLines(const LandmarkReport& r) {
  const LandmarkSolution& s = r.solution;
  std::vector<std::string> lines;
  std::ostringstream head;
  head << "landmarks: " << r.chips.size() << " chips on " << r.shorelines_read << " shorelines, " << s.chips_accepted
       << " accepted, " << s.chips_outliers << " outliers";
  lines.push_back(head.str());
  if (!s.measured) {
    lines.push_back("landmarks: not measured: " + s.why);
    return lines;
  }
  for (size_t k = 0; k < 3; ++k) {
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << "landmarks " << kCorrectionNames[k] << " " << s.value_arcsec[k]
         << " +- " << s.sigma_arcsec[k] << " (" << ToString(s.status[k]) << ")";
    if (s.status[k] != ParameterStatus::kEstimated) line << ": " << s.not_determined_why[k];
    lines.push_back(line.str());
  }
  std::ostringstream fit;
  fit << std::fixed << std::setprecision(2) << "landmarks: chi-square per degree of freedom " << s.chi2_per_dof
      << ", across-coast rms " << s.rms_across_px << " px";
  lines.push_back(fit.str());
  if (!s.warning.empty()) lines.push_back("warning: landmarks: " + s.warning);
  return lines;
}

std::string DeterminedByLine(const LandmarkReport& r) {
  std::ostringstream line;
  line << "determined by:";
  const char* names[6] = {"pitch", "roll", "yaw", "altitude", "scale epsilon", "limb height"};
  for (size_t k = 0; k < 6; ++k) line << (k ? ", " : " ") << names[k] << " " << ToString(r.fused.determined_by[k]);
  if (r.fused.consistency_dof > 0)
    line << std::fixed << std::setprecision(2) << "; limb and landmarks " << (r.fused.consistent ? "agree" : "DISAGREE")
         << " (chi-square " << r.fused.consistency_chi2 << " for " << r.fused.consistency_dof << " dof, p "
         << r.fused.consistency_p << ")";
  return line.str();
}

}  // namespace limbus
