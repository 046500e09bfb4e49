#include "limbus/io/metadata.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "io/json_reader.h"
#include "io/metadata_json.h"
#include "limbus/conventions.h"

namespace limbus {
namespace {

using MetadataReader = internal::JsonReader<MetadataError>;
using namespace internal;

constexpr const char* kFormat = "limbus-image-metadata";
constexpr int kVersion = 1;

RollPitchYaw ReadAngles(const std::optional<MetadataReader>& r) {
  RollPitchYaw a;
  if (!r) return a;
  r->RejectUnknown({"roll_arcsec", "pitch_arcsec", "yaw_arcsec"});
  const auto rule = InRange(-648000.0, 648000.0);  // +-180 deg
  a.roll_rad = RadFromArcsec(r->NumberOr("roll_arcsec", 0.0, rule));
  a.pitch_rad = RadFromArcsec(r->NumberOr("pitch_arcsec", 0.0, rule));
  a.yaw_rad = RadFromArcsec(r->NumberOr("yaw_arcsec", 0.0, rule));
  return a;
}

nlohmann::json AnglesToJson(const RollPitchYaw& a) {
  return {{"roll_arcsec", ArcsecFromRad(a.roll_rad)},
          {"pitch_arcsec", ArcsecFromRad(a.pitch_rad)},
          {"yaw_arcsec", ArcsecFromRad(a.yaw_rad)}};
}

std::shared_ptr<const SensorModel> ReadSensor(const MetadataReader& sensor) {
  const std::string model = sensor.String("model", {"cgms_geos", "frame"});
  if (model == "cgms_geos") {
    sensor.RejectUnknown({"model", "sweep", "coff", "loff", "cfac", "lfac"});
    CgmsParameters p;
    p.sweep = sensor.String("sweep", {"x", "y"}) == "x" ? Sweep::kX : Sweep::kY;
    p.coff = sensor.Number("coff", AnyFinite());
    p.loff = sensor.Number("loff", AnyFinite());
    p.cfac = sensor.Number("cfac", NonZero());
    p.lfac = sensor.Number("lfac", NonZero());
    return std::make_shared<CgmsGeosSensor>(p);
  } else {
    sensor.RejectUnknown({"model", "focal_length_px", "principal_point_px"});
    FrameCameraParameters p;
    p.focal_length_px = sensor.Number("focal_length_px", Positive());
    p.principal_point_px = sensor.Vector2("principal_point_px", AnyFinite());
    return std::make_shared<FrameCamera>(p);
  }
}

// The satellite's position and attitude, checked against the body in `m`.
void ReadSatellite(const MetadataReader& sat, ImageMetadata* out) {
  ImageMetadata& m = *out;
  sat.RejectUnknown({"subsatellite_lon_deg", "distance_m", "position_ecef_m", "attitude", "mounting"});
  const bool by_position = sat.Has("position_ecef_m");
  if (by_position && (sat.Has("subsatellite_lon_deg") || sat.Has("distance_m")))
    sat.FailMessage("position_ecef_m", "give either position_ecef_m or subsatellite_lon_deg with distance_m, not both");
  const std::string where = by_position ? "position_ecef_m" : "distance_m";
  if (by_position) {
    m.satellite.position_in_ecef_m = sat.Vector3("position_ecef_m", AnyFinite());
  } else {
    const double lon_deg = sat.Number("subsatellite_lon_deg", InRange(-180.0, 360.0));
    const double distance_m = sat.Number("distance_m", Positive());
    m.satellite = SatelliteState::FromSubsatellitePoint(RadFromDeg(lon_deg), distance_m);
  }
  m.satellite.attitude = ReadAngles(sat.OptionalChild("attitude"));
  m.satellite.mounting = ReadAngles(sat.OptionalChild("mounting"));
  if (m.body.Implicit(m.satellite.position_in_ecef_m) <= 0.0) {
    std::ostringstream msg;
    msg << std::fixed << std::setprecision(1) << "the satellite is inside or on the body: it is "
        << m.satellite.distance_m()
        << " m from the centre, expected more than the body's radius there (equatorial radius "
        << m.body.equatorial_radius_m() << " m)";
    sat.FailMessage(where, msg.str());
  }
  try {
    m.satellite.Check(m.body);
  } catch (const std::invalid_argument& e) {
    sat.FailMessage(where, e.what());
  }
}

}  // namespace

ImageMetadata ParseImageMetadata(std::string_view json_text, const std::string& source) {
  return internal::ParseImageMetadataJson(MetadataReader::ParseText(std::string(json_text), source), source);
}

ImageMetadata internal::ParseImageMetadataJson(const nlohmann::json& doc, const std::string& source) {
  if (!doc.is_object()) throw MetadataError(source + ": expected a JSON object at the top level");
  MetadataReader root(doc, source);
  root.RejectUnknown({"format", "version", "image", "body", "sensor", "satellite", "scans", "comment"});
  if (root.String("format") != kFormat) root.Fail("format", std::string("\"") + kFormat + "\"", doc["format"]);
  root.Integer("version", kVersion, kVersion);

  ImageMetadata m;
  m.source = source;

  const MetadataReader image = root.Child("image");
  image.RejectUnknown({"width_px", "height_px", "band", "utc"});
  m.width_px = image.Integer("width_px", 1, 1 << 20);
  m.height_px = image.Integer("height_px", 1, 1 << 20);
  m.band = image.String("band", {"visible", "infrared"}) == "visible" ? Band::kVisible : Band::kInfrared;
  try {
    m.utc = UtcTime::Parse(image.String("utc"));
  } catch (const std::invalid_argument& e) {
    image.FailMessage("utc", e.what());
  }

  if (const auto body = root.OptionalChild("body")) {
    body->RejectUnknown({"name", "equatorial_radius_m", "polar_radius_m"});
    const std::string name = body->StringOr("name", "custom");
    if (name == "WGS84" && !body->Has("equatorial_radius_m") && !body->Has("polar_radius_m")) {
      m.body = BodyEllipsoid::Wgs84();
    } else {
      const double a = body->Number("equatorial_radius_m", Positive());
      const double b = body->Number("polar_radius_m", Positive());
      if (b > a)
        body->FailMessage("polar_radius_m", "must not exceed equatorial_radius_m (an oblate body or a sphere)");
      m.body = BodyEllipsoid(a, b, name);
    }
  }

  m.sensor = ReadSensor(root.Child("sensor"));

  ReadSatellite(root.Child("satellite"), &m);

  if (const auto scans = root.OptionalChild("scans")) {
    scans->RejectUnknown({"lines_per_scan", "overlap_lines"});
    m.scans.lines_per_scan = scans->Integer("lines_per_scan", 0, m.height_px);
    m.scans.overlap_lines = scans->IntegerOr("overlap_lines", 0, 0, std::max(0, m.scans.lines_per_scan - 1));
  }
  return m;
}

ImageMetadata LoadImageMetadata(const std::filesystem::path& path) {
  return ParseImageMetadata(internal::ReadTextFile<MetadataError>(path, "metadata file"), path.string());
}

std::string ImageMetadataToJson(const ImageMetadata& m, const std::string& comment) {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  if (!comment.empty()) j["comment"] = comment;
  j["image"] = {
      {"width_px", m.width_px}, {"height_px", m.height_px}, {"band", ToString(m.band)}, {"utc", m.utc.ToIso8601()}};
  if (m.body.name() == "WGS84") {
    j["body"] = {{"name", "WGS84"}};
  } else {
    j["body"] = {{"name", m.body.name()},
                 {"equatorial_radius_m", m.body.equatorial_radius_m()},
                 {"polar_radius_m", m.body.polar_radius_m()}};
  }
  if (const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(m.sensor.get())) {
    const auto& p = cgms->parameters();
    j["sensor"] = {{"model", "cgms_geos"}, {"sweep", ToString(p.sweep)},
                   {"coff", p.coff},       {"loff", p.loff},
                   {"cfac", p.cfac},       {"lfac", p.lfac}};
  } else if (const auto* frame = dynamic_cast<const FrameCamera*>(m.sensor.get())) {
    const auto& p = frame->parameters();
    j["sensor"] = {{"model", "frame"},
                   {"focal_length_px", p.focal_length_px},
                   {"principal_point_px", {p.principal_point_px.x(), p.principal_point_px.y()}}};
  } else {
    throw MetadataError("cannot write metadata for sensor model: " + (m.sensor ? m.sensor->Describe() : "none"));
  }
  const Eigen::Vector3d& p = m.satellite.position_in_ecef_m;
  nlohmann::ordered_json sat;
  if (p.z() == 0.0) {  // in the equatorial plane: the form a user reads and edits
    sat["subsatellite_lon_deg"] = DegFromRad(std::atan2(p.y(), p.x()));
    sat["distance_m"] = p.norm();
  } else {
    sat["position_ecef_m"] = {p.x(), p.y(), p.z()};
  }
  sat["attitude"] = AnglesToJson(m.satellite.attitude);
  sat["mounting"] = AnglesToJson(m.satellite.mounting);
  j["satellite"] = sat;
  j["scans"] = {{"lines_per_scan", m.scans.lines_per_scan}, {"overlap_lines", m.scans.overlap_lines}};
  return j.dump(2) + "\n";
}

void SaveImageMetadata(const ImageMetadata& m, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw MetadataError(path.string() + ": cannot write the metadata file");
  out << ImageMetadataToJson(m);
  if (!out) throw MetadataError(path.string() + ": writing the metadata file failed");
}

}  // namespace limbus
