#include "limbus/io/disk_report.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/json_reader.h"
#include "io/json_writer.h"
#include "io/landmarks_json.h"
#include "io/number_text.h"
#include "limbus/conventions.h"
#include "limbus/io/limits.h"
#include "limbus/io/navigation_out.h"
#include "limbus/version.h"

namespace limbus {
namespace {

using DiskReportReader = internal::JsonReader<InputError>;
using internal::CsvNumber;

Ellipse ImageEllipseFromJson(const DiskReportReader& r) {
  return {r.Vector2("centre_px", internal::AnyFinite()), r.Number("semi_major_px", internal::NonNegative()),
          r.Number("semi_minor_px", internal::NonNegative()), RadFromDeg(r.Number("tilt_deg", internal::AnyFinite()))};
}

nlohmann::ordered_json FitJson(const EllipseFit& f) {
  nlohmann::ordered_json fit;
  fit["method"] = ToString(f.method);
  fit["ellipse_aux"] = internal::EllipseJson(f.ellipse, "m");
  fit["rms_residual_m"] = f.rms_residual;
  fit["tilt_fixed"] = f.tilt_fixed;
  fit["coverage_deg"] = DegFromRad(f.coverage_rad);
  if (!f.message.empty()) fit["note"] = f.message;
  if (f.covariance) {
    const auto& cov = *f.covariance;
    fit["sigma"] = {{"centre_x_m", std::sqrt(cov(0, 0))},
                    {"centre_y_m", std::sqrt(cov(1, 1))},
                    {"semi_major_m", std::sqrt(cov(2, 2))},
                    {"semi_minor_m", std::sqrt(cov(3, 3))},
                    {"tilt_arcsec", ArcsecFromRad(std::sqrt(cov(4, 4)))}};
  }
  return fit;
}

nlohmann::ordered_json PolynomialJson(const GeoreferencingPolynomial& p) {
  nlohmann::ordered_json terms = nlohmann::ordered_json::array();
  for (int k = 0; k < p.unknowns; ++k)
    terms.push_back({{"i", p.exponents[static_cast<size_t>(k)].first},
                     {"j", p.exponents[static_cast<size_t>(k)].second},
                     {"column", p.coefficients(k, 0)},
                     {"line", p.coefficients(k, 1)}});
  return {{"fitted", p.fitted},
          {"degree", p.degree},
          {"unknowns", p.unknowns},
          {"rank", p.rank},
          {"origin_px", {p.origin_px.x(), p.origin_px.y()}},
          {"scale_px", p.scale_px},
          {"maps", "observed (column, line) -> reference (column, line); monomials of ((m, n) - origin) / scale"},
          {"terms", terms},
          {"residual_rms_px", p.rms_px},
          {"residual_max_px", p.max_px}};
}

nlohmann::ordered_json SourceJson(const ImageInput& in) {
  nlohmann::ordered_json j;
  j["format"] = in.format;
  j["files"] = in.files;
  if (!in.channel.empty()) j["channel"] = in.channel;
  if (!in.platform.empty()) j["platform"] = in.platform;
  if (!in.instrument.empty()) j["instrument"] = in.instrument;
  if (in.slot_utc) j["slot_utc"] = in.slot_utc->ToIso8601();
  nlohmann::ordered_json nav = nlohmann::ordered_json::array();
  for (const NavigationSource& n : in.navigation)
    nav.push_back({{"field", n.field}, {"value", n.value}, {"from", n.from}});
  j["navigation"] = nav;
  j["notes"] = in.notes;
  if (in.actual_satellite_ecef_m) j["satellite_actual_ecef_m"] = internal::Vector3Json(*in.actual_satellite_ecef_m);
  return j;
}

// The estimate's sigmas, statuses and priors (issue 16), and for a masked edge where the mask lies.
void AddEstimateJson(const CorrectionEstimate& est, nlohmann::ordered_json* out) {
  nlohmann::ordered_json& j = *out;
  nlohmann::ordered_json uncertainty, status, prior;
  for (size_t k = 0; k < 6; ++k) {
    uncertainty[kCorrectionNames[k]] = est.sigma[k];
    status[kCorrectionNames[k]] = ToString(est.status[k]);
    prior[kCorrectionNames[k]] = {{"mean", est.prior_mean[k]}, {"sigma", est.prior_sigma[k]}};
  }
  j["corrections"]["limb_height_m"] = est.value[5];
  j["uncertainty"] = uncertainty;
  j["status"] = status;
  j["estimate"] = {
      {"size", ToString(est.size)}, {"point_sigma_m", est.point_sigma_m},       {"rms_residual_m", est.rms_residual_m},
      {"points", est.points},       {"effective_points", est.effective_points}, {"prior", prior}};
  if (est.edge_texture_sigma_m > 0.0)
    j["estimate"]["edge_texture"] = {{"sigma_m", est.edge_texture_sigma_m},
                                     {"run_points", est.edge_texture_run_points}};
  j["estimate"]["edge_radial_sigma_m"] = est.edge_radial_sigma_m;
  if (est.edge_profile_groups > 0)
    j["estimate"]["edge_profile"] = {{"sectors", est.edge_profile_groups}, {"sigma_m", est.edge_profile_sigma_m}};
  if (est.mask_centre_measured)
    j["estimate"]["mask_centre"] = {
        {"pitch_arcsec", est.mask_centre_arcsec.x()},
        {"roll_arcsec", est.mask_centre_arcsec.y()},
        {"sigma_arcsec", {est.mask_centre_sigma_arcsec.x(), est.mask_centre_sigma_arcsec.y()}},
        {"means", "where the provider's mask is centred from the navigated disk centre; not a correction"}};
}

// The pitch and roll as the Earth's shift at the sub-satellite point (io/navigation_out.h).
// A curve's points, [column, line] to a thousandth of a pixel (the view's need; the file stays small).
nlohmann::ordered_json CurveJson(const std::vector<Eigen::Vector2d>& px) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const Eigen::Vector2d& p : px) a.push_back({std::round(p.x() * 1e3) / 1e3, std::round(p.y() * 1e3) / 1e3});
  return a;
}

// Each curve of limb_curves_image: at most 4096 points of finite [column, line]; empty when absent.
std::vector<Eigen::Vector2d> CurveFromJson(const nlohmann::json& doc, const char* name, const std::string& source) {
  std::vector<Eigen::Vector2d> out;
  const auto curves = doc.find("limb_curves_image");
  if (curves == doc.end() || !curves->is_object() || !curves->contains(name)) return out;
  const nlohmann::json& a = (*curves)[name];
  const std::string field = std::string("limb_curves_image.") + name;
  if (!a.is_array() || a.size() > 4096)
    throw InputError(source + ": field '" + field + "': expected an array of at most 4096 [column, line] points");
  for (const auto& p : a) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() ||
        !std::isfinite(p[0].get<double>()) || !std::isfinite(p[1].get<double>()))
      throw InputError(source + ": field '" + field + "': expected [column, line] points of finite numbers");
    out.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return out;
}

nlohmann::ordered_json InrJson(const InrShift& s) {
  const auto axis = [](double px, double km, double urad, double sigma_px, double sigma_km, double sigma_urad,
                       const std::string& status) {
    return nlohmann::ordered_json{{"px", px},
                                  {"km", km},
                                  {"urad", urad},
                                  {"sigma_px", sigma_px},
                                  {"sigma_km", sigma_km},
                                  {"sigma_urad", sigma_urad},
                                  {"status", status}};
  };
  return {{"means",
           "the Earth's apparent shift in the image, true minus nominal navigation, at the sub-satellite "
           "point: east and north positive (-pitch, -roll)"},
          {"east",
           axis(s.east_px, s.east_km, s.east_urad, s.east_sigma_px, s.east_sigma_km, s.east_sigma_urad, s.east_status)},
          {"north", axis(s.north_px, s.north_km, s.north_urad, s.north_sigma_px, s.north_sigma_km, s.north_sigma_urad,
                         s.north_status)},
          {"image_shift_px", {s.image_shift_px.x(), s.image_shift_px.y()}},
          {"image_sigma_px", {s.image_sigma_px.x(), s.image_sigma_px.y()}}};
}

// The ellipses on the auxiliary plane and in the image, and the limbs' curves.
void AddEllipsesJson(const DiskReport& r, nlohmann::ordered_json* out) {
  nlohmann::ordered_json& j = *out;
  j["fitted_ellipse_aux"] = internal::EllipseJson(r.fit.ellipse, "m");
  j["reference_ellipse_aux"] = internal::EllipseJson(
      Ellipse{Eigen::Vector2d::Zero(), r.reference.semi_major_m, r.reference.semi_minor_m, 0.0}, "m");
  j["fitted_ellipse_image"] = internal::EllipseJson(r.fitted_image_px, "px");
  j["reference_ellipse_image"] = internal::EllipseJson(r.reference_image_px, "px");
  j["geometric_fit_ellipse_image"] = internal::EllipseJson(r.geometric_fit_image_px, "px");
  j["limb_curves_image"] = {{"estimate", CurveJson(r.estimate_limb_px)},
                            {"geometric_fit", CurveJson(r.geometric_fit_limb_px)},
                            {"reference", CurveJson(r.reference_limb_px)}};
}

}  // namespace

std::string DiskReportToJson(const DiskReport& r, const ImageMetadata& meta, const DiskPipelineOptions& o,
                             const std::string& image_path, const std::string& points_path, const ImageInput* source,
                             const LandmarkReport* landmarks, const std::string& chips_path) {
  nlohmann::ordered_json j;
  j["format"] = "limbus-disk-report";
  j["version"] = 2;  // 2: plain names (docs/report.md, "Version 1 names")
  j["limbus_version"] = Version();
  j["limbus_instruction_set"] = InstructionSet();  // two such builds' numbers differ in their last digits
  j["image"] = image_path;
  j["image_utc"] = meta.utc.ToIso8601();
  j["metadata"] = meta.source;
  if (!points_path.empty()) j["points_file"] = points_path;
  if (source) j["source"] = SourceJson(*source);
  j["options"] = {{"edge_mode", ToString(o.edge_mode)},
                  {"fit_method", ToString(o.fit_method)},
                  {"apriori_pointing_arcsec", ArcsecFromRad(o.apriori_pointing_rad)},
                  {"distance_uncertainty_m", o.distance_uncertainty_m},
                  {"neighbourhood_px", o.neighbourhood_px},
                  {"fourier_terms", o.fourier_terms},
                  {"limb_height_m", o.limb_height_m},
                  {"polynomial_degree", o.polynomial_degree}};
  const auto& s = r.segmentation;
  j["segmentation"] = {{"space_share_model", s.eta_model},
                       {"space_share_used", s.eta_used},
                       {"lit_share_model", s.lit_share_model},
                       {"share_margin", s.epsilon},
                       {"bracket_low", s.b_min},
                       {"bracket_high", s.b_max},
                       {"threshold", s.threshold},
                       {"threshold_source", s.threshold_source},
                       {"space_level", s.space_level},
                       {"limb_level", s.limb_level},
                       {"edge_level", s.edge_level},
                       {"disk_pixels", s.disk_pixels},
                       {"flagged_pixels", s.flagged_pixels},
                       {"region", s.region},
                       {"region_pixels", s.region_pixels},
                       {"band_half_width_px", s.band_half_width_px}};
  if (!s.region_note.empty()) j["segmentation"]["region_note"] = s.region_note;
  nlohmann::ordered_json counts;
  counts["found"] = r.points.size();
  for (PointFlag f : kAllPointFlags) counts[ToString(f)] = r.counts.count(f) ? r.counts.at(f) : 0;
  j["points"] = counts;
  j["fit"] = FitJson(r.fit);
  AddEllipsesJson(r, &j);
  const auto& c = r.corrections;
  j["corrections"] = {{"pitch_arcsec", c.pitch_arcsec},
                      {"roll_arcsec", c.roll_arcsec},
                      {"yaw_arcsec", c.yaw_arcsec},
                      {"altitude_m", c.altitude_m},
                      {"scale_epsilon", c.scale_epsilon}};
  AddEstimateJson(r.estimate, &j);
  j["estimate"]["limb_texture_share"] = r.limb_texture_share;
  j["quality"] = {{"ok", r.quality.ok},
                  {"edge", ToString(r.edge.edge)},
                  {"masked_share", r.edge.masked_share},
                  {"errors", r.quality.errors},
                  {"warnings", r.quality.warnings}};
  j["closed_form_corrections"] = {
      {"pitch_arcsec", c.pitch_paper_arcsec}, {"roll_arcsec", c.roll_paper_arcsec}, {"altitude_m", c.altitude_paper_m}};
  j["centre_shift_px"] = c.centre_shift_px;
  j["inr"] = InrJson(InrShiftOf(r.estimate, meta));
  j["image_orientation"] = {{"north", r.orientation.north_up ? "up" : "down"},
                            {"east", r.orientation.east_right ? "right" : "left"}};
  j["polynomial"] = PolynomialJson(r.polynomial);
  if (landmarks) j["landmarks"] = internal::LandmarksJson(*landmarks, chips_path, true);
  nlohmann::ordered_json timing;
  double total = 0;
  for (const auto& [stage, ms] : r.stage_ms) timing[stage] = ms, total += ms;
  timing["total"] = total;
  j["time_ms"] = timing;
  return j.dump(2) + "\n";
}

std::string PointsCsv(const DiskReport& r) {
  std::ostringstream out;
  out << "column,line,aux_x_m,aux_y_m,flag,residual_m\n" << std::setprecision(10);
  for (const auto& p : r.points)
    out << p.pixel.x() << ',' << p.pixel.y() << ',' << p.aux_m.x() << ',' << p.aux_m.y() << ',' << ToString(p.flag)
        << ',' << p.residual_m << '\n';
  return out.str();
}

void WritePointsCsv(const DiskReport& r, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write the points file");
  out << PointsCsv(r);
  if (!out) throw InputError(path.string() + ": writing the points file failed");
}

std::vector<EdgePointRecord> ReadPointsCsv(const std::filesystem::path& path) {
  RequireRegularFile(path, "points file");
  // The JSON files' limit: 256 MiB is some four million points, more than any image gives.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxTextFileBytes)
    throw InputError(path.string() + ": the points file is " + std::to_string(size >> 20) + " MiB, more than the " +
                     std::to_string(kMaxTextFileBytes >> 20) + " MiB limit (is it the right file?)");
  std::ifstream csv(path, std::ios::binary);
  if (!csv) throw InputError(path.string() + ": cannot open the points file");
  return ParsePointsCsv(csv, path.string());
}

std::vector<EdgePointRecord> ParsePointsCsv(std::istream& csv, const std::string& source) {
  static const char* const kColumns[6] = {"column", "line", "aux_x_m", "aux_y_m", "flag", "residual_m"};
  std::string line;
  std::getline(csv, line);
  if (line != "column,line,aux_x_m,aux_y_m,flag,residual_m")
    throw InputError(source + ": line 1: expected the header column,line,aux_x_m,aux_y_m,flag,residual_m");
  std::vector<EdgePointRecord> out;
  for (long long number = 2; std::getline(csv, line); ++number) {
    const std::string where = source + ": line " + std::to_string(number);
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (cells.size() != 6)
      throw InputError(where + ": expected 6 comma-separated cells, got " + std::to_string(cells.size()));
    EdgePointRecord p;
    p.pixel = {CsvNumber(cells[0], where, kColumns[0]), CsvNumber(cells[1], where, kColumns[1])};
    p.aux_m = {CsvNumber(cells[2], where, kColumns[2]), CsvNumber(cells[3], where, kColumns[3])};
    const auto flag = PointFlagFromString(cells[4]);
    if (!flag)
      throw InputError(where + ": column 'flag': expected kept, segmentation, radius16, circle17 or fourier18, got \"" +
                       cells[4] + "\"");
    p.flag = *flag;
    p.residual_m = CsvNumber(cells[5], where, kColumns[5]);
    out.push_back(p);
  }
  return out;
}

DiskReportSummary SummariseDiskReport(const DiskReport& r, const DiskPipelineOptions& o, const std::string& image_path,
                                      const std::string& points_path, const ImageInput* source,
                                      const ImageMetadata* navigation) {
  DiskReportSummary s;
  if (navigation) {
    const InrShift inr = InrShiftOf(r.estimate, *navigation);
    s.inr_east = {inr.east_px, inr.east_sigma_px, inr.east_km, inr.east_urad};
    s.inr_north = {inr.north_px, inr.north_sigma_px, inr.north_km, inr.north_urad};
  }
  s.image_path = image_path;
  s.image_files = {image_path};
  s.source_format = "PNG/TIFF";
  if (source) {
    s.source_format = source->format;
    s.source_channel = source->channel;
    s.source_platform = source->platform;
    s.source_instrument = source->instrument;
    if (source->slot_utc) s.source_slot_utc = source->slot_utc->ToIso8601();
    if (!source->files.empty()) s.image_files = source->files;
  }
  s.points_path = points_path;
  s.fit_method = ToString(r.fit.method);
  s.edge_mode = ToString(o.edge_mode);
  s.tilt_fixed = r.fit.tilt_fixed;
  s.points_found = static_cast<long long>(r.points.size());
  s.points_kept = r.counts.count(PointFlag::kKept) ? r.counts.at(PointFlag::kKept) : 0;
  s.rms_residual_m = r.fit.rms_residual;
  s.corrections = r.corrections;
  for (size_t k = 0; k < 6; ++k) {
    s.sigma[k] = r.estimate.sigma[k];
    s.status[k] = ToString(r.estimate.status[k]);
    s.prior_mean[k] = r.estimate.prior_mean[k];
    s.prior_sigma[k] = r.estimate.prior_sigma[k];
  }
  s.limb_height_m = r.estimate.value[5];
  s.coverage_deg = DegFromRad(r.fit.coverage_rad);
  s.quality_ok = r.quality.ok;
  s.quality_errors = r.quality.errors;
  s.quality_warnings = r.quality.warnings;
  s.edge = ToString(r.edge.edge);
  s.fitted_image_px = r.fitted_image_px;
  s.reference_image_px = r.reference_image_px;
  s.geometric_fit_image_px = r.geometric_fit_image_px;
  s.estimate_limb_px = r.estimate_limb_px;
  s.geometric_fit_limb_px = r.geometric_fit_limb_px;
  s.reference_limb_px = r.reference_limb_px;
  s.orientation = r.orientation;
  return s;
}

namespace {

// The estimate's sigmas and statuses and the quality block; a report written
// before they existed has none (statuses "unknown").
void ReadEstimateSummary(const DiskReportReader& r, const nlohmann::json& doc, DiskReportSummary* s) {
  const auto uncertainty = r.OptionalChild("uncertainty");
  const auto status = r.OptionalChild("status");
  for (size_t k = 0; k < 6; ++k) {
    if (uncertainty && uncertainty->Has(kCorrectionNames[k]))
      s->sigma[k] = uncertainty->Number(kCorrectionNames[k], internal::NonNegative());
    if (status && status->Has(kCorrectionNames[k]))
      s->status[k] = status->String(kCorrectionNames[k], {"estimated", "prior", "fixed"});
  }
  if (const auto estimate = r.OptionalChild("estimate"))
    if (const auto prior = estimate->OptionalChild("prior"))
      for (size_t k = 0; k < 6; ++k) {
        if (!prior->Has(kCorrectionNames[k])) continue;
        const DiskReportReader one = prior->Child(kCorrectionNames[k]);
        s->prior_mean[k] = one.Number("mean", internal::AnyFinite());
        s->prior_sigma[k] = one.Number("sigma", internal::NonNegative());
      }
  const DiskReportReader c = r.Child("corrections");
  if (c.Has("limb_height_m")) s->limb_height_m = c.Number("limb_height_m", internal::AnyFinite());
  if (const auto q = r.OptionalChild("quality")) {
    s->quality_ok = q->BoolOr("ok", true);
    s->edge = q->StringOr("edge", "limb");
    auto strings = [&](const char* key) {
      std::vector<std::string> out;
      const auto& a = doc["quality"][key];
      if (!a.is_array()) q->FailMessage(key, "expected an array of strings");
      for (const auto& x : a) {
        if (!x.is_string()) q->FailMessage(key, "expected an array of strings");
        out.push_back(x.get<std::string>());
      }
      return out;
    };
    s->quality_errors = strings("errors");
    s->quality_warnings = strings("warnings");
  }
}

}  // namespace

DiskReportSummary ParseDiskReport(const std::string& json_text, const std::string& source) {
  const nlohmann::json doc = DiskReportReader::ParseText(json_text, source);
  const DiskReportReader r(doc, source);
  if (r.String("format") != "limbus-disk-report")
    r.FailMessage("format", "expected \"limbus-disk-report\" (a report written by limbus disk)");
  DiskReportSummary s;
  s.image_path = r.String("image");
  s.image_files = {s.image_path};
  s.source_format = "PNG/TIFF";
  if (r.Has("image_utc")) {
    const std::string utc = r.String("image_utc");
    try {
      s.image_utc = UtcTime::Parse(utc);
    } catch (const std::invalid_argument& e) {
      r.FailMessage("image_utc", std::string("expected an ISO 8601 UTC time: ") + e.what());
    }
  }
  if (const auto src = r.OptionalChild("source")) {
    s.source_format = src->String("format");
    const auto& files = doc["source"]["files"];
    if (!files.is_array() || files.empty() ||
        !std::all_of(files.begin(), files.end(), [](const auto& f) { return f.is_string(); }))
      src->FailMessage("files", "expected a non-empty array of file names");
    s.image_files = files.get<std::vector<std::string>>();
    s.source_channel = src->StringOr("channel", "");
    s.source_platform = src->StringOr("platform", "");
    s.source_instrument = src->StringOr("instrument", "");
    s.source_slot_utc = src->StringOr("slot_utc", "");
  }
  s.points_path = r.StringOr("points_file", "");
  s.fit_method = r.Child("fit").String("method");
  s.edge_mode = r.Child("options").String("edge_mode");
  s.tilt_fixed = r.Child("fit").BoolOr("tilt_fixed", false);
  s.rms_residual_m = r.Child("fit").Number("rms_residual_m", internal::NonNegative());
  s.points_found = static_cast<long long>(r.Child("points").Number("found", internal::NonNegative()));
  s.points_kept = static_cast<long long>(r.Child("points").Number("kept", internal::NonNegative()));
  const DiskReportReader c = r.Child("corrections");
  s.corrections.pitch_arcsec = c.Number("pitch_arcsec", internal::AnyFinite());
  s.corrections.roll_arcsec = c.Number("roll_arcsec", internal::AnyFinite());
  s.corrections.yaw_arcsec = c.Number("yaw_arcsec", internal::AnyFinite());
  s.corrections.altitude_m = c.Number("altitude_m", internal::AnyFinite());
  s.corrections.scale_epsilon = c.Number("scale_epsilon", internal::Positive());
  s.corrections.centre_shift_px = r.Number("centre_shift_px", internal::NonNegative());
  s.coverage_deg = r.Child("fit").NumberOr("coverage_deg", 360.0, internal::NonNegative());
  ReadEstimateSummary(r, doc, &s);
  s.fitted_image_px = ImageEllipseFromJson(r.Child("fitted_ellipse_image"));
  s.reference_image_px = ImageEllipseFromJson(r.Child("reference_ellipse_image"));
  // A report from before the geometric fit's ellipse was written: none (the view draws what it has).
  if (r.Has("geometric_fit_ellipse_image"))
    s.geometric_fit_image_px = ImageEllipseFromJson(r.Child("geometric_fit_ellipse_image"));
  s.estimate_limb_px = CurveFromJson(doc, "estimate", source);
  s.geometric_fit_limb_px = CurveFromJson(doc, "geometric_fit", source);
  s.reference_limb_px = CurveFromJson(doc, "reference", source);
  if (const auto inr = r.OptionalChild("inr")) {  // reports before issue 42 have none: NaN
    for (const char* axis : {"east", "north"}) {
      const auto a = inr->Child(axis);
      auto& v = std::string(axis) == "east" ? s.inr_east : s.inr_north;
      v = {a.Number("px", internal::AnyFinite()), a.Number("sigma_px", internal::NonNegative()),
           a.Number("km", internal::AnyFinite()), a.Number("urad", internal::AnyFinite())};
    }
  }
  if (const auto o = r.OptionalChild("image_orientation")) {
    s.orientation.north_up = o->String("north", {"up", "down"}) == "up";
    s.orientation.east_right = o->String("east", {"right", "left"}) == "right";
  }
  return s;
}

std::vector<std::string> EstimateTextLines(const DiskReportSummary& s) {
  static const char* const kLabel[6] = {"pitch", "roll", "yaw", "altitude", "scale epsilon", "limb height"};
  const double values[6] = {s.corrections.pitch_arcsec, s.corrections.roll_arcsec,   s.corrections.yaw_arcsec,
                            s.corrections.altitude_m,   s.corrections.scale_epsilon, s.limb_height_m};
  auto number = [](size_t k, double v) {
    char b[40];
    if (k < 3)
      std::snprintf(b, sizeof b, "%.2f\"", v);
    else if (k == 4)
      std::snprintf(b, sizeof b, "%.6f", v);
    else
      std::snprintf(b, sizeof b, "%.0f m", v);
    return std::string(b);
  };
  std::vector<std::string> lines;
  for (size_t k = 0; k < 6; ++k) {
    const std::string& st = s.status[k];
    std::string line = std::string(kLabel[k]) + ": ";
    if (st == "prior") {
      char cover[60];
      std::snprintf(cover, sizeof cover, "%.0f deg of limb", s.coverage_deg);
      // The value is the posterior's; the prior beside it shows how little the arc moved it.
      line += (s.edge == "masked" ? std::string("not measured by a masked edge")
                                  : "not estimable from this arc (" + std::string(cover) + ")") +
              ": " + number(k, values[k]) + " +- " + number(k, s.sigma[k]);
      if (std::isfinite(s.prior_mean[k]) && std::isfinite(s.prior_sigma[k]))
        line += " (prior " + number(k, s.prior_mean[k]) + " +- " + number(k, s.prior_sigma[k]) + ")";
    } else if (st == "fixed") {
      line += "fixed at " + number(k, values[k]) + (k == 3 ? " (the limb height is estimated)" : " (not estimated)");
    } else {
      line += number(k, values[k]) + (st == "unknown" ? "" : " +- " + number(k, s.sigma[k]));
    }
    lines.push_back(line);
  }
  for (const auto& e : s.quality_errors) lines.push_back("IMPLAUSIBLE: " + e);
  for (const auto& w : s.quality_warnings) lines.push_back("warning: " + w);
  return lines;
}

bool ShiftMeasured(const DiskReportSummary& s) {
  const auto counts = [&](size_t k) { return s.status[k] == "estimated" || s.status[k] == "unknown"; };
  return counts(0) || counts(1);
}

namespace {

// "0.35 +- 0.11 px (1.05 km) south" of one INR axis (px, sigma px, km, urad).
std::string ShiftPhrase(const std::array<double, 4>& inr, const char* positive, const char* negative) {
  char b[96];
  std::snprintf(b, sizeof b, "%.2f +- %.2f px (%.2f km) %s", std::abs(inr[0]), inr[1], std::abs(inr[2]),
                inr[0] >= 0.0 ? positive : negative);
  return b;
}

std::string NotMeasuredWhy(const DiskReportSummary& s) {
  if (s.edge == "masked")
    return "the edge is the provider's mask, not the Earth, and no landmark measured it (--measure both)";
  if (s.points_kept < 20) return "too few kept edge points (" + std::to_string(s.points_kept) + ")";
  char b[96];
  std::snprintf(b, sizeof b, "%.0f deg of limb halve no correction's prior", s.coverage_deg);
  return b;
}

}  // namespace

std::string VerdictLine(const DiskReportSummary& s) {
  static const char* const kLabel[6] = {"pitch", "roll", "yaw", "altitude", "scale epsilon", "limb height"};
  if (!s.quality_ok)
    return "VERDICT: IMPLAUSIBLE: " + (s.quality_errors.empty() ? "the quality checks failed" : s.quality_errors[0]);
  if (s.status[0] == "unknown" && s.status[1] == "unknown")
    return "VERDICT: NOT KNOWN: the report is older than the corrections' statuses (run limbus disk again)";
  std::string measured;
  for (size_t k = 0; k < 6; ++k)
    if (s.status[k] == "estimated") measured += (measured.empty() ? "" : ", ") + std::string(kLabel[k]);
  if (measured.empty()) return "VERDICT: NOT MEASURED: " + NotMeasuredWhy(s);
  const bool pitch = s.status[0] == "estimated", roll = s.status[1] == "estimated";
  std::string line =
      std::string("VERDICT: ") + (pitch && roll ? "MEASURED" : "PARTLY MEASURED") + " (" + measured + ")";
  std::vector<std::string> parts;
  if (roll && std::isfinite(s.inr_north[0])) parts.push_back(ShiftPhrase(s.inr_north, "north", "south"));
  if (pitch && std::isfinite(s.inr_east[0])) parts.push_back(ShiftPhrase(s.inr_east, "east", "west"));
  if (parts.empty()) return line;
  line += ": the Earth lies " + parts[0] + (parts.size() > 1 ? " and " + parts[1] : "") +
          " of the nominal navigation at the sub-satellite point";
  return line;
}

std::vector<std::string> CorrectionTextLines(const DiskReportSummary& s) {
  char buf[200];
  std::vector<std::string> lines;
  std::snprintf(buf, sizeof buf, "fit %s, edges %s, edge type %s", s.fit_method.c_str(), s.edge_mode.c_str(),
                s.edge.c_str());
  lines.emplace_back(buf);
  for (const auto& line : EstimateTextLines(s)) lines.push_back(line);
  std::snprintf(buf, sizeof buf, "centre shift %.3f px; points: %lld found, %lld kept, rms %.1f m",
                s.corrections.centre_shift_px, s.points_found, s.points_kept, s.rms_residual_m);
  lines.emplace_back(buf);
  return lines;
}

}  // namespace limbus
