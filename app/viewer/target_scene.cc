#include "viewer/target_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTransform.h>
#include <vtkTransformPolyDataFilter.h>

#include "limbus/geometry/ellipsoid.h"
#include "limbus/io/metadata.h"
#include "viewer/scene_parts.h"

namespace limbus::app {
namespace {

struct MarkerStyle {
  const char* name;
  SceneColour colour;
};
const MarkerStyle kMarkers[] = {{"collinearity", {1.0, 0.6, 0.1}},
                                {"sines", {0.9, 0.3, 0.9}},
                                {"optimal", {0.2, 1.0, 0.3}},
                                {"truth", {1.0, 1.0, 1.0}}};
// The optimal estimate, its ellipsoid and the target in the overview share its colour.
constexpr SceneColour kOptimalColour = {0.2, 1.0, 0.3};

vtkSmartPointer<vtkLookupTable> ResidualColours(double max_residual) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetRange(0.0, max_residual);
  lut->SetHueRange(0.66, 0.0);  // blue (0) to red (max)
  lut->SetNumberOfTableValues(64);
  lut->Build();
  return lut;
}

void AimCamera(vtkRenderer* r, const Eigen::Vector3d& focus, const Eigen::Vector3d& from, const Eigen::Vector3d& up,
               double half_height) {
  vtkCamera* c = r->GetActiveCamera();
  c->ParallelProjectionOn();
  c->SetFocalPoint(focus.x(), focus.y(), focus.z());
  const Eigen::Vector3d pos = focus + from.normalized() * 10.0 * half_height;
  c->SetPosition(pos.x(), pos.y(), pos.z());
  c->SetViewUp(up.x(), up.y(), up.z());
  c->SetParallelScale(half_height);
  r->ResetCameraClippingRange();
}

}  // namespace

namespace {

// The reference point, the local east-north-up frame there, the markers in it
// and the zoom's extent (a few times the largest distance between the markers).
void SetLocalFrame(const TargetSceneInput& in, TargetScene* scene) {
  TargetScene& s = *scene;
  s.origin_m = in.estimates_m.count("optimal") ? in.estimates_m.at("optimal") : in.estimates_m.begin()->second;
  // Local east-north-up at the reference point.
  const Geodetic g = BodyEllipsoid::Wgs84().GeodeticFromEcef(s.origin_m);
  const double sl = std::sin(g.lon_rad), cl = std::cos(g.lon_rad), sp = std::sin(g.lat_rad), cp = std::cos(g.lat_rad);
  s.enu_from_ecef << -sl, cl, 0, -sp * cl, -sp * sl, cp, cp * cl, cp * sl, sp;
  std::map<std::string, Eigen::Vector3d> markers = in.estimates_m;
  if (in.truth_m) markers["truth"] = *in.truth_m;
  double spread = 5.0;
  for (const auto& [name, p] : markers) {
    s.marker_enu_m[name] = s.enu_from_ecef * (p - s.origin_m);
    spread = std::max(spread, s.marker_enu_m[name].norm());
  }
  if (in.covariance_m2) spread = std::max(spread, std::sqrt(in.covariance_m2->diagonal().maxCoeff()) * 3.0);
  s.zoom_half_width_m = 2.0 * spread;
}

// The track and rays in km (overview) and the rays across the zoom box in m,
// each ray's cell scalar its whitened residual.
void BuildRayGeometry(const TargetSceneInput& in, TargetScene* scene) {
  TargetScene& s = *scene;
  const size_t n = in.camera_positions_m.size();
  auto enu = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return s.enu_from_ecef * (p - s.origin_m); };
  // Overview, in km: the track and each ray from the camera to the reference point's depth.
  auto track_pts = vtkSmartPointer<vtkPoints>::New();
  auto track_lines = vtkSmartPointer<vtkCellArray>::New();
  auto ray_pts = vtkSmartPointer<vtkPoints>::New();
  auto ray_lines = vtkSmartPointer<vtkCellArray>::New();
  auto ray_res = vtkSmartPointer<vtkDoubleArray>::New();
  ray_res->SetName("whitened_residual");
  auto near_pts = vtkSmartPointer<vtkPoints>::New();
  auto near_lines = vtkSmartPointer<vtkCellArray>::New();
  auto near_res = vtkSmartPointer<vtkDoubleArray>::New();
  near_res->SetName("whitened_residual");

  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d cam = enu(in.camera_positions_m[i]);
    const Eigen::Vector3d dir = s.enu_from_ecef * in.directions[i];  // target -> camera
    track_pts->InsertNextPoint(cam.x() / 1e3, cam.y() / 1e3, cam.z() / 1e3);
    // The ray's closest approach to the reference point (the origin).
    const Eigen::Vector3d closest = cam - dir * cam.dot(dir);
    const vtkIdType a = ray_pts->InsertNextPoint(cam.x() / 1e3, cam.y() / 1e3, cam.z() / 1e3);
    const vtkIdType b = ray_pts->InsertNextPoint(closest.x() / 1e3, closest.y() / 1e3, closest.z() / 1e3);
    const vtkIdType ids[2] = {a, b};
    ray_lines->InsertNextCell(2, ids);
    const double res = in.whitened_residuals.empty() ? 0.0 : in.whitened_residuals[i];
    ray_res->InsertNextValue(res);
    // Near the target, in metres: the ray across the zoom box.
    const Eigen::Vector3d p0 = closest - dir * s.zoom_half_width_m * 1.5,
                          p1 = closest + dir * s.zoom_half_width_m * 1.5;
    const vtkIdType c0 = near_pts->InsertNextPoint(p0.data()), c1 = near_pts->InsertNextPoint(p1.data());
    const vtkIdType nids[2] = {c0, c1};
    near_lines->InsertNextCell(2, nids);
    near_res->InsertNextValue(res);
  }
  for (vtkIdType i = 0; i + 1 < static_cast<vtkIdType>(n); ++i) {
    const vtkIdType ids[2] = {i, i + 1};
    track_lines->InsertNextCell(2, ids);
  }
  s.track = vtkSmartPointer<vtkPolyData>::New();
  s.track->SetPoints(track_pts);
  s.track->SetLines(track_lines);
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i) verts->InsertNextCell(1, &i);
  s.track->SetVerts(verts);
  s.rays = vtkSmartPointer<vtkPolyData>::New();
  s.rays->SetPoints(ray_pts);
  s.rays->SetLines(ray_lines);
  s.rays->GetCellData()->SetScalars(ray_res);
  s.near_rays = vtkSmartPointer<vtkPolyData>::New();
  s.near_rays->SetPoints(near_pts);
  s.near_rays->SetLines(near_lines);
  s.near_rays->GetCellData()->SetScalars(near_res);
}

vtkSmartPointer<vtkActor> RayActor(vtkPolyData* poly, vtkLookupTable* lut, double max_residual) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->SetLookupTable(lut);
  mapper->SetScalarModeToUseCellData();
  mapper->SetScalarRange(0.0, max_residual);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLineWidth(2.0f);
  actor->GetProperty()->LightingOff();
  return actor;
}

// 1-sigma ellipsoid of the optimal estimate, in the local frame.
vtkSmartPointer<vtkPolyData> ErrorEllipsoid(const TargetScene& s, const Eigen::Matrix3d& covariance_m2) {
  const Eigen::Matrix3d cov_enu = s.enu_from_ecef * covariance_m2 * s.enu_from_ecef.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov_enu);
  const Eigen::Matrix3d axes = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  auto unit = vtkSmartPointer<vtkSphereSource>::New();
  unit->SetRadius(1.0);
  unit->SetThetaResolution(32);
  unit->SetPhiResolution(16);
  auto transform = vtkSmartPointer<vtkTransform>::New();
  const Eigen::Vector3d c = s.marker_enu_m.count("optimal") ? s.marker_enu_m.at("optimal") : Eigen::Vector3d::Zero();
  double m[16] = {axes(0, 0), axes(0, 1), axes(0, 2), c.x(), axes(1, 0), axes(1, 1), axes(1, 2), c.y(),
                  axes(2, 0), axes(2, 1), axes(2, 2), c.z(), 0,          0,          0,          1};
  transform->SetMatrix(m);
  auto filter = vtkSmartPointer<vtkTransformPolyDataFilter>::New();
  filter->SetInputConnection(unit->GetOutputPort());
  filter->SetTransform(transform);
  filter->Update();
  return filter->GetOutput();
}

// The scalar bar, the legend and the text panel.
void AddAnnotations(const TargetSceneInput& in, vtkLookupTable* lut, TargetScene* scene) {
  TargetScene& s = *scene;
  s.scalar_bar = vtkSmartPointer<vtkScalarBarActor>::New();
  s.scalar_bar->SetLookupTable(lut);
  s.scalar_bar->SetTitle("residual (sigma)");
  s.scalar_bar->SetNumberOfLabels(4);
  s.scalar_bar->SetUnconstrainedFontSize(true);
  s.scalar_bar->GetTitleTextProperty()->SetFontSize(12);
  s.scalar_bar->GetLabelTextProperty()->SetFontSize(12);
  s.scalar_bar->SetPosition(0.70, 0.1);
  s.scalar_bar->SetWidth(0.26);
  s.scalar_bar->SetHeight(0.5);
  s.overview->AddActor2D(s.scalar_bar);

  std::vector<LegendEntry> entries;
  for (const MarkerStyle& m : kMarkers)
    if (s.marker_enu_m.count(m.name)) entries.push_back({m.name, m.colour});
  if (s.ellipsoid) entries.push_back({"optimal 1-sigma ellipsoid", kOptimalColour});
  s.legend = MakeLegend(entries, 0.62, 0.78, 0.37, 0.21);
  for (const auto& e : entries) s.legend_entries.push_back(e.text);
  s.zoom->AddActor2D(s.legend);

  std::string text;
  for (const auto& line : in.text_lines) text += line + "\n";
  char buf[120];
  std::snprintf(buf, sizeof buf, "left: track and rays (km); right: +-%.0f m around the estimate", s.zoom_half_width_m);
  text += buf;
  s.text = vtkSmartPointer<vtkTextActor>::New();
  s.text->SetInput(text.c_str());
  s.text->GetTextProperty()->SetFontSize(13);
  s.text->GetTextProperty()->SetFontFamilyToCourier();
  s.text->GetTextProperty()->SetColor(1, 1, 1);
  s.text->SetPosition(8, 8);
  s.zoom->AddActor2D(s.text);
}

// Fixed cameras: the overview from the side of the track (perpendicular to
// it, horizontal), the zoom from above and to the south-east.
void AimCameras(const TargetSceneInput& in, TargetScene* scene) {
  TargetScene& s = *scene;
  auto enu = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return s.enu_from_ecef * (p - s.origin_m); };
  const Eigen::Vector3d first = enu(in.camera_positions_m.front()) / 1e3,
                        last = enu(in.camera_positions_m.back()) / 1e3;
  Eigen::Vector3d along = last - first;
  along.z() = 0.0;
  if (along.norm() < 1e-9) along = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(along.normalized());
  const Eigen::Vector3d mid = 0.5 * (first + last);
  const double half = 0.6 * std::max((last - first).norm(), 2.0 * std::abs(mid.z()));
  AimCamera(s.overview, Eigen::Vector3d(mid.x(), mid.y(), 0.5 * mid.z()), side, Eigen::Vector3d::UnitZ(), half);
  AimCamera(s.zoom, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.6, -0.8, 1.2), Eigen::Vector3d::UnitZ(),
            s.zoom_half_width_m);
}

}  // namespace

TargetScene BuildTargetScene(const TargetSceneInput& in) {
  if (in.camera_positions_m.empty() || in.camera_positions_m.size() != in.directions.size())
    throw InputError("target scene: no rays (or positions and directions of different counts)");
  if (in.estimates_m.empty()) throw InputError("target scene: no estimate");
  TargetScene s;
  SetLocalFrame(in, &s);
  BuildRayGeometry(in, &s);
  double max_res = 3.0;
  for (double r : in.whitened_residuals) max_res = std::max(max_res, std::isfinite(r) ? r : 0.0);
  auto lut = ResidualColours(max_res);

  s.overview = vtkSmartPointer<vtkRenderer>::New();
  s.overview->SetBackground(0.05, 0.05, 0.08);
  auto track_actor = FlatActor(s.track, {1.0, 1.0, 1.0}, 2.0, 6.0);
  s.overview->AddActor(track_actor);
  s.overview->AddActor(RayActor(s.rays, lut, max_res));
  auto target_glyph = vtkSmartPointer<vtkSphereSource>::New();
  target_glyph->SetRadius(5.0);  // km
  target_glyph->Update();
  s.overview->AddActor(FlatActor(target_glyph->GetOutput(), kOptimalColour));

  s.zoom = vtkSmartPointer<vtkRenderer>::New();
  s.zoom->SetBackground(0.08, 0.08, 0.1);
  s.zoom->AddActor(RayActor(s.near_rays, lut, max_res));
  const double marker_r = s.zoom_half_width_m / 30.0;
  for (const MarkerStyle& m : kMarkers) {
    const auto it = s.marker_enu_m.find(m.name);
    if (it == s.marker_enu_m.end()) continue;
    auto sphere = vtkSmartPointer<vtkSphereSource>::New();
    sphere->SetCenter(it->second.data());
    sphere->SetRadius(marker_r);
    sphere->SetThetaResolution(16);
    sphere->SetPhiResolution(16);
    sphere->Update();
    s.zoom->AddActor(FlatActor(sphere->GetOutput(), m.colour));
  }
  if (in.covariance_m2) {
    s.ellipsoid = ErrorEllipsoid(s, *in.covariance_m2);
    auto actor = FlatActor(s.ellipsoid, kOptimalColour);
    actor->GetProperty()->SetRepresentationToWireframe();
    actor->GetProperty()->SetOpacity(0.5);
    s.zoom->AddActor(actor);
  }
  AddAnnotations(in, lut, &s);
  AimCameras(in, &s);
  return s;
}

}  // namespace limbus::app
