// Reading and writing target observation files (docs/targets.md).
#include "limbus/io/target_observations.h"

#include <sstream>

#include <nlohmann/json.hpp>

#include "io/json_reader.h"
#include "io/json_writer.h"
#include "limbus/conventions.h"
#include "limbus/geometry/ellipsoid.h"

namespace limbus {
namespace {

using ObservationsReader = internal::JsonReader<TargetGeolocationError>;
using ReportReader = internal::JsonReader<InputError>;

nlohmann::json EstimatesJson(const TargetReport& r) {
  nlohmann::json estimates = nlohmann::json::object();
  if (r.collinearity)
    estimates["collinearity"] = {{"position_m", internal::Vector3Json(r.collinearity->position_m)},
                                 {"rays_used", r.collinearity->rays_used}};
  if (r.sines)
    estimates["sines"] = {{"position_m", internal::Vector3Json(r.sines->position_m)},
                          {"pairs_used", r.sines->pairs_used},
                          {"pairs_degenerate", r.sines->pairs_degenerate}};
  if (r.optimal)
    estimates["optimal"] = {
        {"position_m", internal::Vector3Json(r.optimal->position_m)},
        {"covariance_m2", internal::Matrix3Json(r.optimal->covariance_m2)},
        {"shared_rotation_arcsec", internal::Vector3Json(r.optimal->shared_rotation_rad / kRadPerArcsec)},
        {"rejected_rays", r.optimal->rejected_rays},
        {"whitened_residuals", r.optimal->whitened_residuals},
        {"chi2", r.optimal->chi2}};
  return estimates;
}

// The numbers of an array field, each checked by `rule`.
std::vector<double> Numbers(const ReportReader& r, const std::string& key, size_t max_size,
                            const internal::NumberRule& rule) {
  std::vector<double> out;
  for (const auto& e : r.Array(key, max_size)) {
    if (!e.second->is_number() || !std::isfinite(e.second->get<double>()) || !rule.ok(e.second->get<double>()))
      throw InputError(r.source() + ": field '" + e.first + "': expected " + rule.text + ", got " + e.second->dump());
    out.push_back(e.second->get<double>());
  }
  return out;
}

void ReadEstimates(const ReportReader& estimates, TargetReport* out) {
  using internal::AnyFinite;
  if (const auto c = estimates.OptionalChild("collinearity")) {
    out->collinearity = CollinearityResult{};
    out->collinearity->position_m = c->Vector3("position_m", AnyFinite());
    out->collinearity->rays_used = c->Integer("rays_used", 0, 1 << 30);
  }
  if (const auto s = estimates.OptionalChild("sines")) {
    out->sines = SinesResult{};
    out->sines->position_m = s->Vector3("position_m", AnyFinite());
    out->sines->pairs_used = s->Integer("pairs_used", 0, 1 << 30);
    out->sines->pairs_degenerate = s->Integer("pairs_degenerate", 0, 1 << 30);
  }
  if (const auto o = estimates.OptionalChild("optimal")) {
    OptimalResult r;
    r.position_m = o->Vector3("position_m", AnyFinite());
    r.covariance_m2 = o->Matrix3("covariance_m2");
    r.shared_rotation_rad = o->Vector3("shared_rotation_arcsec", AnyFinite()) * kRadPerArcsec;
    for (double i : Numbers(*o, "rejected_rays", 1 << 24, internal::NonNegative()))
      r.rejected_rays.push_back(static_cast<int>(i));
    r.whitened_residuals = Numbers(*o, "whitened_residuals", 1 << 24, internal::NonNegative());
    r.chi2 = o->Number("chi2", internal::NonNegative());
    out->optimal = r;
  }
}

}  // namespace

TargetObservations ParseTargetObservations(const std::string& json_text, const std::string& source) {
  const nlohmann::json doc = ObservationsReader::ParseText(json_text, source);
  const ObservationsReader root(doc, source);
  root.RejectUnknown({"format", "version", "frame", "name", "truth_m", "shared_rotation_sigma_arcsec",
                      "shared_rotation_cov_rad2", "exposures"});
  root.StringOr("format", "limbus-target-observations", {"limbus-target-observations"});
  root.IntegerOr("version", 1, 1, 1);
  root.StringOr("frame", "ecef", {"ecef"});
  TargetObservations obs;
  obs.name = root.StringOr("name", "");
  if (root.Has("truth_m")) obs.truth_m = root.Vector3("truth_m", internal::AnyFinite());
  if (root.Has("shared_rotation_sigma_arcsec") && root.Has("shared_rotation_cov_rad2"))
    root.FailMessage("shared_rotation_cov_rad2",
                     "give either shared_rotation_sigma_arcsec or shared_rotation_cov_rad2");
  if (root.Has("shared_rotation_sigma_arcsec")) {
    const Eigen::Vector3d s =
        root.Vector3("shared_rotation_sigma_arcsec", internal::InRange(0.0, 3600.0)) * kRadPerArcsec;
    obs.model.shared_rotation_cov_rad2 = s.cwiseProduct(s).asDiagonal();
  } else if (root.Has("shared_rotation_cov_rad2")) {
    obs.model.shared_rotation_cov_rad2 = root.Matrix3("shared_rotation_cov_rad2");
  }
  bool any_time = false;
  for (const auto& element : root.Array("exposures", 100000)) {
    const ObservationsReader e = root.Element(element);
    e.RejectUnknown({"camera_position_m", "direction", "position_sigma_m", "position_cov_m2", "direction_sigma_arcsec",
                     "direction_cov_rad2", "j_from_camera", "time_s"});
    TargetRay ray;
    ray.camera_position_m = e.Vector3("camera_position_m", internal::InRange(-1e9, 1e9));
    if (BodyEllipsoid::Wgs84().Implicit(ray.camera_position_m) <= 0.0) {
      std::ostringstream msg;
      msg << "the camera is inside the Earth: " << ray.camera_position_m.norm()
          << " m from its centre (expected ECEF metres of a camera above the WGS84 ellipsoid)";
      e.FailMessage("camera_position_m", msg.str());
    }
    ray.direction = e.Vector3("direction", internal::InRange(-1.0 - 1e-6, 1.0 + 1e-6));
    if (std::abs(ray.direction.norm() - 1.0) > 1e-6)
      e.FailMessage("direction",
                    "expected a unit vector (|e| = 1 within 1e-6), got |e| = " + std::to_string(ray.direction.norm()));
    if (e.Has("position_sigma_m") == e.Has("position_cov_m2"))
      e.FailMessage("position_sigma_m", "give exactly one of position_sigma_m (metres) or position_cov_m2");
    if (e.Has("position_sigma_m")) {
      const double s = e.Number("position_sigma_m", internal::InRange(0.0, 1e6));
      ray.position_cov_m2 = Eigen::Matrix3d::Identity() * s * s;
    } else {
      ray.position_cov_m2 = e.Matrix3("position_cov_m2");
    }
    if (e.Has("direction_sigma_arcsec") == e.Has("direction_cov_rad2"))
      e.FailMessage("direction_sigma_arcsec",
                    "give exactly one of direction_sigma_arcsec (across the ray, each axis) or direction_cov_rad2");
    if (e.Has("direction_sigma_arcsec")) {
      const double s = e.Number("direction_sigma_arcsec", internal::InRange(0.0, 36000.0)) * kRadPerArcsec;
      ray.direction_cov_rad2 = s * s * (Eigen::Matrix3d::Identity() - ray.direction * ray.direction.transpose());
    } else {
      ray.direction_cov_rad2 = e.Matrix3("direction_cov_rad2");
    }
    if (e.Has("j_from_camera")) ray.j_from_camera = e.Matrix3("j_from_camera");
    if (e.Has("time_s")) {
      obs.time_s.push_back(e.Number("time_s", internal::AnyFinite()));
      any_time = true;
    } else if (any_time) {
      e.FailMessage("time_s", "is missing here but given for an earlier exposure");
    }
    obs.rays.push_back(ray);
  }
  if (any_time && obs.time_s.size() != obs.rays.size())
    root.FailMessage("exposures", "time_s must be given for every exposure or for none");
  ValidateTargetRays(obs.rays, source);
  return obs;
}

TargetObservations LoadTargetObservations(const std::filesystem::path& path) {
  return ParseTargetObservations(internal::ReadTextFile<TargetGeolocationError>(path, "target observation file"),
                                 path.string());
}

std::string TargetObservationsToJson(const TargetObservations& obs) {
  nlohmann::json doc;
  doc["format"] = "limbus-target-observations";
  doc["version"] = 1;
  doc["frame"] = "ecef";
  if (!obs.name.empty()) doc["name"] = obs.name;
  if (obs.truth_m) doc["truth_m"] = internal::Vector3Json(*obs.truth_m);
  if (obs.model.shared_rotation_cov_rad2.cwiseAbs().maxCoeff() > 0.0)
    doc["shared_rotation_cov_rad2"] = internal::Matrix3Json(obs.model.shared_rotation_cov_rad2);
  nlohmann::json exposures = nlohmann::json::array();
  for (size_t i = 0; i < obs.rays.size(); ++i) {
    const TargetRay& r = obs.rays[i];
    nlohmann::json e;
    if (i < obs.time_s.size()) e["time_s"] = obs.time_s[i];
    e["camera_position_m"] = internal::Vector3Json(r.camera_position_m);
    e["position_cov_m2"] = internal::Matrix3Json(r.position_cov_m2);
    e["direction"] = internal::Vector3Json(r.direction);
    e["direction_cov_rad2"] = internal::Matrix3Json(r.direction_cov_rad2);
    if (r.j_from_camera) e["j_from_camera"] = internal::Matrix3Json(*r.j_from_camera);
    exposures.push_back(e);
  }
  doc["exposures"] = exposures;
  return doc.dump(2) + "\n";
}

std::string TargetReportToJson(const TargetReport& r) {
  nlohmann::json report;
  report["format"] = "limbus-target-report";
  report["version"] = 1;
  report["observations"] = r.observations;
  report["frame"] = "ecef";
  report["estimates"] = EstimatesJson(r);
  if (!r.not_estimated.empty()) report["not_estimated"] = r.not_estimated;
  if (r.truth_m) report["truth_m"] = internal::Vector3Json(*r.truth_m);
  // The rays, for the viewer: where each camera was and where its ray points.
  nlohmann::json rays = nlohmann::json::array();
  for (size_t i = 0; i < r.rays.size(); ++i) {
    nlohmann::json ray = {{"camera_position_m", internal::Vector3Json(r.rays[i].camera_position_m)},
                          {"direction", internal::Vector3Json(r.rays[i].direction)}};
    if (i < r.time_s.size()) ray["time_s"] = r.time_s[i];
    if (r.optimal && i < r.optimal->whitened_residuals.size())
      ray["whitened_residual"] = r.optimal->whitened_residuals[i];
    rays.push_back(ray);
  }
  report["rays"] = rays;
  return report.dump(2) + "\n";
}

TargetReport ParseTargetReport(const std::string& json_text, const std::string& source) {
  const nlohmann::json doc = ReportReader::ParseText(json_text, source);
  const ReportReader root(doc, source);
  if (root.String("format") != "limbus-target-report")
    root.FailMessage("format", "expected \"limbus-target-report\" (written by limbus targets solve)");
  TargetReport out;
  out.observations = root.StringOr("observations", source);
  ReadEstimates(root.Child("estimates"), &out);
  if (const auto n = root.OptionalChild("not_estimated"))
    for (const char* method : {"collinearity", "sines", "optimal"})
      if (n->Has(method)) out.not_estimated[method] = n->String(method);
  if (root.Has("truth_m")) out.truth_m = root.Vector3("truth_m", internal::AnyFinite());
  for (const auto& e : root.Array("rays", 1 << 24)) {
    const ReportReader ray = root.Element(e);
    TargetRay t;
    t.camera_position_m = ray.Vector3("camera_position_m", internal::AnyFinite());
    t.direction = ray.Vector3("direction", internal::AnyFinite());
    if (ray.Has("time_s")) out.time_s.push_back(ray.Number("time_s", internal::AnyFinite()));
    out.rays.push_back(t);
  }
  if (out.time_s.size() != out.rays.size()) out.time_s.clear();
  return out;
}

}  // namespace limbus
