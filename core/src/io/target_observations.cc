// Reading and writing target observation files (docs/targets.md).
#include <nlohmann/json.hpp>

#include "io/json_reader.h"
#include "limbus/conventions.h"
#include "limbus/targets/target_geolocation.h"

namespace limbus {
namespace {

using Reader = internal::JsonReader<TargetGeolocationError>;

nlohmann::json MatrixJson(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}
nlohmann::json VectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

TargetObservations ParseTargetObservations(const std::string& json_text, const std::string& source) {
  const nlohmann::json doc = Reader::ParseText(json_text, source);
  const Reader root(doc, source);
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
    const Reader e = root.Element(element);
    e.RejectUnknown({"camera_position_m", "direction", "position_sigma_m", "position_cov_m2", "direction_sigma_arcsec",
                     "direction_cov_rad2", "j_from_camera", "time_s"});
    TargetRay ray;
    ray.camera_position_m = e.Vector3("camera_position_m", internal::InRange(-1e9, 1e9));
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
  if (obs.truth_m) doc["truth_m"] = VectorJson(*obs.truth_m);
  if (obs.model.shared_rotation_cov_rad2.cwiseAbs().maxCoeff() > 0.0)
    doc["shared_rotation_cov_rad2"] = MatrixJson(obs.model.shared_rotation_cov_rad2);
  nlohmann::json exposures = nlohmann::json::array();
  for (size_t i = 0; i < obs.rays.size(); ++i) {
    const TargetRay& r = obs.rays[i];
    nlohmann::json e;
    if (i < obs.time_s.size()) e["time_s"] = obs.time_s[i];
    e["camera_position_m"] = VectorJson(r.camera_position_m);
    e["position_cov_m2"] = MatrixJson(r.position_cov_m2);
    e["direction"] = VectorJson(r.direction);
    e["direction_cov_rad2"] = MatrixJson(r.direction_cov_rad2);
    if (r.j_from_camera) e["j_from_camera"] = MatrixJson(*r.j_from_camera);
    exposures.push_back(e);
  }
  doc["exposures"] = exposures;
  return doc.dump(2) + "\n";
}

}  // namespace limbus
