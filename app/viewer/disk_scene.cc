#include "viewer/disk_scene.h"

#include <algorithm>
#include <cmath>

#include <vtkCellArray.h>
#include <vtkGlyphSource2D.h>
#include <vtkImageData.h>
#include <vtkImageMapToWindowLevelColors.h>
#include <vtkImageMapper3D.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedShortArray.h>

#include "limbus/conventions.h"
#include "viewer/layout.h"

namespace limbus::app {
namespace {

Eigen::Vector2d World(const Eigen::Vector2d& pixel) { return {pixel.x(), -pixel.y()}; }

vtkSmartPointer<vtkPolyData> Polyline(const std::vector<Eigen::Vector2d>& pixels, bool closed, int dash_every = 0) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& p : pixels) {
    const Eigen::Vector2d w = World(p);
    points->InsertNextPoint(w.x(), w.y(), 0.3);  // lines above the points (0.2)
  }
  const vtkIdType n = static_cast<vtkIdType>(pixels.size());
  const vtkIdType segments = closed ? n : n - 1;
  for (vtkIdType i = 0; i < segments; ++i) {
    if (dash_every > 0 && (i / dash_every) % 2 == 1) continue;  // gaps make a dashed line
    const vtkIdType ids[2] = {i, (i + 1) % n};
    lines->InsertNextCell(2, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(lines);
  return poly;
}

std::vector<Eigen::Vector2d> EllipsePixels(const Ellipse& e, int n = 720) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) out.push_back(e.PointAt(2 * kPi * i / n));
  return out;
}

}  // namespace

const std::vector<PointLayerStyle>& PointLayerStyles() {
  static const std::vector<PointLayerStyle> styles = {
      {"kept", "kept edge points", {0.2, 0.9, 0.2}},
      {"segmentation", "rejected: segmentation", {0.6, 0.6, 0.6}},
      {"radius16", "rejected: radius (16)", {1.0, 0.2, 0.2}},
      {"circle17", "rejected: local circle (17)", {1.0, 0.2, 1.0}},
      {"fourier18", "rejected: Fourier (18)", {1.0, 0.6, 0.1}},
  };
  return styles;
}

std::pair<double, double> WindowLevelFromHistogram(const cv::Mat& image) {
  const int bins = image.depth() == CV_16U ? 65536 : 256;
  std::vector<long long> hist(static_cast<size_t>(bins), 0);
  for (int n = 0; n < image.rows; ++n)
    for (int m = 0; m < image.cols; ++m)
      ++hist[image.depth() == CV_16U ? image.at<std::uint16_t>(n, m) : image.at<std::uint8_t>(n, m)];
  const double total = static_cast<double>(image.total());
  double lo = 0, hi = bins - 1;
  long long cum = 0;
  bool have_lo = false;
  for (int b = 0; b < bins; ++b) {
    cum += hist[static_cast<size_t>(b)];
    if (!have_lo && cum >= 0.005 * total) lo = b, have_lo = true;
    if (cum >= 0.998 * total) {
      hi = b;
      break;
    }
  }
  if (hi <= lo) hi = lo + 1;
  return {hi - lo, 0.5 * (hi + lo)};
}

namespace {

// The image, flipped so that line 0 is at the top (y = 0) and line n at y = -n,
// grey from the histogram's window and level.
void AddImage(const cv::Mat& image, DiskScene* out) {
  DiskScene& scene = *out;
  if (image.empty()) return;
  cv::Mat grey16;
  image.convertTo(grey16, CV_16U);  // 8-bit values stay 0..255; window/level comes from the same values
  auto data = vtkSmartPointer<vtkImageData>::New();
  data->SetDimensions(grey16.cols, grey16.rows, 1);
  data->SetOrigin(0.0, -(grey16.rows - 1.0), 0.0);
  data->AllocateScalars(VTK_UNSIGNED_SHORT, 1);
  auto* dst = static_cast<std::uint16_t*>(data->GetScalarPointer());
  for (int r = 0; r < grey16.rows; ++r) {
    const std::uint16_t* src = grey16.ptr<std::uint16_t>(grey16.rows - 1 - r);
    std::copy(src, src + grey16.cols, dst + static_cast<size_t>(r) * static_cast<size_t>(grey16.cols));
  }
  std::tie(scene.window, scene.level) = WindowLevelFromHistogram(image);
  auto wl = vtkSmartPointer<vtkImageMapToWindowLevelColors>::New();
  wl->SetInputData(data);
  wl->SetWindow(scene.window);
  wl->SetLevel(scene.level);
  wl->SetOutputFormatToRGB();
  scene.image_actor = vtkSmartPointer<vtkImageActor>::New();
  scene.image_actor->GetMapper()->SetInputConnection(wl->GetOutputPort());
  scene.image_actor->InterpolateOff();
  scene.renderer->AddActor(scene.image_actor);
}

constexpr SceneColour kEstimateColour{1.0, 0.9, 0.1}, kGeometricColour{1.0, 0.55, 0.8},
    kReferenceColour{0.2, 0.85, 1.0};

// The correction vector (reference -> estimate's centre), magnified to a
// tenth of the disk radius so that a sub-pixel shift can be seen, with its
// 1-sigma ellipse round the tip; nothing where the shift was not measured.
void AddCorrectionVector(const DiskSceneInput& in, DiskScene* out) {
  DiskScene& scene = *out;
  const Eigen::Vector2d shift = in.fitted_px.centre - in.reference_px.centre;
  const double target = 0.1 * in.reference_px.semi_major;
  scene.correction_magnification = shift.norm() > 1e-9 ? std::max(1.0, target / shift.norm()) : 1.0;
  if (!in.shift_measured) {
    scene.correction_vector = Polyline({}, false);
    return;
  }
  const Eigen::Vector2d tip = in.reference_px.centre + scene.correction_magnification * shift;
  const Eigen::Vector2d dir = shift.norm() > 1e-9 ? Eigen::Vector2d(shift.normalized()) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d side(-dir.y(), dir.x());
  const double head = 0.015 * in.reference_px.semi_major;
  std::vector<Eigen::Vector2d> arrow = {in.reference_px.centre, tip, tip - head * (dir + 0.5 * side), tip,
                                        tip - head * (dir - 0.5 * side)};
  scene.correction_vector = Polyline(arrow, false);
  scene.layer_actors["correction"] = FlatActor(scene.correction_vector, {1.0, 1.0, 1.0}, 2.0);
  const Eigen::Vector2d sigma = scene.correction_magnification * in.shift_sigma_px;
  if (sigma.minCoeff() > 0.0) {
    const Ellipse one_sigma{tip, std::max(sigma.x(), sigma.y()), std::min(sigma.x(), sigma.y()),
                            sigma.x() >= sigma.y() ? 0.0 : kPi / 2.0};
    scene.layer_actors["correction_sigma"] = FlatActor(Polyline(EllipsePixels(one_sigma), true), {1.0, 1.0, 1.0}, 1.0);
  }
}

// Ellipses (the estimate's limb solid yellow, the geometric fit's pink, the
// reference dashed cyan), their centres and the correction vector.
void AddEllipses(const DiskSceneInput& in, DiskScene* out) {
  DiskScene& scene = *out;
  // The report's curves where it has them: an ellipse fitted to a limb is up to a pixel off it.
  const auto curve = [](const std::vector<Eigen::Vector2d>& px, const Ellipse& e) {
    return px.size() >= 3 ? px : EllipsePixels(e);
  };
  scene.fitted_ellipse = Polyline(curve(in.estimate_limb_px, in.fitted_px), true);
  scene.reference_ellipse = Polyline(curve(in.reference_limb_px, in.reference_px), true, 6);
  scene.layer_actors["fitted"] = FlatActor(scene.fitted_ellipse, kEstimateColour, 2.0);
  scene.layer_actors["reference"] = FlatActor(scene.reference_ellipse, kReferenceColour, 2.0);
  if (in.geometric_fit_px) {
    scene.geometric_fit_curve = Polyline(curve(in.geometric_fit_limb_px, *in.geometric_fit_px), true);
    scene.layer_actors["geometric_fit"] = FlatActor(scene.geometric_fit_curve, kGeometricColour, 1.0);
  }
  AddCorrectionVector(in, out);

  const double cross = 0.02 * in.reference_px.semi_major;
  for (const auto& [name, c, colour] :
       {std::tuple{"fitted_centre", in.fitted_px.centre, SceneColour{1.0, 0.9, 0.1}},
        std::tuple{"reference_centre", in.reference_px.centre, SceneColour{0.2, 0.85, 1.0}}}) {
    auto poly = Polyline({c - Eigen::Vector2d(cross, 0), c + Eigen::Vector2d(cross, 0)}, false);
    auto v = Polyline({c - Eigen::Vector2d(0, cross), c + Eigen::Vector2d(0, cross)}, false);
    poly->GetLines()->InsertNextCell(2, std::array<vtkIdType, 2>{0, 1}.data());
    auto pts = poly->GetPoints();
    const vtkIdType a = pts->InsertNextPoint(v->GetPoint(0)), b = pts->InsertNextPoint(v->GetPoint(1));
    const vtkIdType ids[2] = {a, b};
    poly->GetLines()->InsertNextCell(2, ids);
    scene.layer_actors[name] = FlatActor(poly, colour, 2.0);
  }
}

// Edge points, one layer per flag.
void AddPointLayers(const DiskSceneInput& in, DiskScene* out) {
  DiskScene& scene = *out;
  for (const auto& style : PointLayerStyles()) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& point : in.points) {
      if (point.flag != style.flag) continue;
      const Eigen::Vector2d w = World(point.pixel);
      const vtkIdType id = points->InsertNextPoint(w.x(), w.y(), 0.2);
      verts->InsertNextCell(1, &id);
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetVerts(verts);
    scene.points[style.flag] = poly;
    scene.layer_actors[style.flag] = FlatActor(poly, style.colour, 1.0, style.flag == "kept" ? 2.0 : 3.0);
  }
}

// The landmark chips: each coast through the corrected navigation (accepted
// in green, the others in grey) and each accepted chip's measured shift as
// an arrow magnified kChipMagnification times.
constexpr double kChipMagnification = 20.0;

void AddChips(const DiskSceneInput& in, DiskScene* out) {
  if (in.chips.empty()) return;
  for (const bool accepted : {false, true}) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto lines = vtkSmartPointer<vtkCellArray>::New();
    for (const SceneChip& c : in.chips) {
      if (c.accepted != accepted || c.coast_px.size() < 2) continue;
      lines->InsertNextCell(static_cast<vtkIdType>(c.coast_px.size()));
      for (const Eigen::Vector2d& p : c.coast_px) {
        const Eigen::Vector2d w = World(p);
        lines->InsertCellPoint(points->InsertNextPoint(w.x(), w.y(), 0.15));
      }
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetLines(lines);
    const std::string name = accepted ? "coasts_accepted" : "coasts_rejected";
    out->layer_actors[name] =
        FlatActor(poly, accepted ? SceneColour{0.3, 1.0, 0.45} : SceneColour{0.55, 0.55, 0.55}, accepted ? 2.0 : 1.0);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  for (const SceneChip& c : in.chips) {
    if (!c.accepted) continue;
    const Eigen::Vector2d a = World(c.centre_px), b = World(c.centre_px + kChipMagnification * c.shift_px);
    const vtkIdType ids[2] = {points->InsertNextPoint(a.x(), a.y(), 0.25), points->InsertNextPoint(b.x(), b.y(), 0.25)};
    lines->InsertNextCell(2, ids);
  }
  poly->SetPoints(points);
  poly->SetLines(lines);
  out->layer_actors["chip_shifts"] = FlatActor(poly, {1.0, 0.3, 0.9}, 2.0);
}

// Insets: four kept points spread along the arc the points cover (labelled by
// position angle), and the worst kept point.
std::vector<DiskScene::Inset> Insets(const DiskSceneInput& in) {
  std::vector<Eigen::Vector2d> kept, any;
  for (const auto& p : in.points) (p.flag == "kept" ? kept : any).push_back(p.pixel);
  std::vector<DiskScene::Inset> insets;
  for (const InsetSpot& s : SpreadInsets(kept.empty() ? any : kept, in.fitted_px.centre, 4, in.half_turn))
    insets.push_back({s.label, s.centre_px});
  const ScenePoint* worst = nullptr;
  for (const auto& p : in.points)
    if (p.flag == "kept" && (!worst || std::abs(p.residual_m) > std::abs(worst->residual_m))) worst = &p;
  if (worst) {
    char label[96];
    std::snprintf(label, sizeof label, "worst kept: %.0f m", worst->residual_m);
    insets.push_back({label, worst->pixel});
  }
  return insets;
}

// Legend: the two ellipses, the vector, then each point layer with its count; the text panel.
void AddLegendAndText(const DiskSceneInput& in, DiskScene* out) {
  DiskScene& scene = *out;
  std::vector<LegendEntry> entries = {{"estimated limb (the corrections, priors included)", kEstimateColour}};
  if (in.geometric_fit_px)
    entries.push_back({"geometric fit (residuals and whiskers measure from it)", kGeometricColour});
  entries.push_back({"reference ellipse (dashed)", kReferenceColour});
  char buf[160];
  if (in.shift_measured)
    std::snprintf(buf, sizeof buf, "correction vector x%.0f, its 1-sigma ellipse", scene.correction_magnification);
  else
    std::snprintf(buf, sizeof buf, "correction vector: not drawn (the shift is not measured)");
  entries.push_back({buf, {1.0, 1.0, 1.0}});
  for (const auto& style : PointLayerStyles()) {
    std::snprintf(buf, sizeof buf, "%s (%lld)", style.label.c_str(),
                  static_cast<long long>(scene.points[style.flag]->GetNumberOfPoints()));
    entries.push_back({buf, style.colour});
  }
  if (!in.chips.empty()) {
    long long accepted = 0;
    for (const SceneChip& c : in.chips) accepted += c.accepted ? 1 : 0;
    std::snprintf(buf, sizeof buf, "coasts, corrected navigation: accepted chips (%lld)", accepted);
    entries.push_back({buf, {0.3, 1.0, 0.45}});
    std::snprintf(buf, sizeof buf, "other chips (%lld)", static_cast<long long>(in.chips.size()) - accepted);
    entries.push_back({buf, {0.55, 0.55, 0.55}});
    std::snprintf(buf, sizeof buf, "chip shift x%.0f", kChipMagnification);
    entries.push_back({buf, {1.0, 0.3, 0.9}});
  }
  scene.legend = MakeLegend(entries, 0.02, 0.02, 0.96, 0.96);  // fills its own panel (ShowDiskScene)
  for (const auto& e : entries) scene.legend_entries.push_back(e.text);

  std::string text;
  for (const auto& line : in.text_lines) text += line + "\n";
  scene.text = vtkSmartPointer<vtkTextActor>::New();
  scene.text->SetInput(text.c_str());
  scene.text->GetTextProperty()->SetFontSize(14);
  scene.text->GetTextProperty()->SetColor(1, 1, 1);
  scene.text->GetTextProperty()->SetFontFamilyToCourier();
  scene.text->SetPosition(10, 10);
}

}  // namespace

DiskScene BuildDiskScene(const DiskSceneInput& in) {
  DiskScene scene;
  scene.renderer = vtkSmartPointer<vtkRenderer>::New();
  scene.renderer->SetBackground(0.05, 0.05, 0.08);
  AddImage(in.image, &scene);
  AddEllipses(in, &scene);
  AddPointLayers(in, &scene);
  AddChips(in, &scene);
  for (const auto& [name, actor] : scene.layer_actors) scene.renderer->AddActor(actor);
  scene.insets = Insets(in);
  AddLegendAndText(in, &scene);
  return scene;
}

}  // namespace limbus::app
