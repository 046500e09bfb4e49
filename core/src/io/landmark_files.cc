#include "limbus/io/landmark_files.h"

#include <iomanip>
#include <map>
#include <sstream>

#include "io/landmarks_json.h"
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
