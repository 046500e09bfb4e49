#include "viewer/viewer.h"

#include <cstdio>
#include <functional>
#include <iostream>

#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkFloatArray.h>
#include <vtkInteractorStyleImage.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include "limbus/conventions.h"
#include "viewer/headless.h"
#include "viewer/layout.h"
#include "viewer/overlays.h"
#include "viewer/render.h"

namespace limbus::app {

vtkSmartPointer<vtkRenderer> ResidualChartRenderer(const DiskSceneInput& input, const ViewOptions& o) {
  // Residual (m) against position angle about the fitted centre (deg), one
  // point series per rule; the y range is +-6 RMS of the kept points so that
  // the rejected ones pile up at the borders instead of flattening the rest.
  double sum = 0;
  int kept = 0;
  for (const auto& p : input.points)
    if (p.flag == "kept") sum += p.residual_m * p.residual_m, ++kept;
  const double range = kept > 0 ? 6.0 * std::sqrt(sum / kept) : 1000.0;
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  chart->SetTitle("residual (m) vs position angle (deg)");
  chart->GetBackgroundBrush()->SetColor(0, 0, 0, 210);  // the layer above the image is not cleared
  chart->GetTitleProperties()->SetFontSize(std::max(9, o.height_px / 80));
  chart->GetTitleProperties()->SetColor(1, 1, 1);
  for (int axis : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
    chart->GetAxis(axis)->GetLabelProperties()->SetColor(1, 1, 1);
    chart->GetAxis(axis)->GetLabelProperties()->SetFontSize(std::max(8, o.height_px / 90));
    chart->GetAxis(axis)->SetTitle("");
  }
  chart->GetAxis(vtkAxis::BOTTOM)->SetRange(-180, 180);
  chart->GetAxis(vtkAxis::BOTTOM)->SetBehavior(vtkAxis::FIXED);
  chart->GetAxis(vtkAxis::LEFT)->SetRange(-range, range);
  chart->GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
  for (const auto& style : PointLayerStyles()) {
    auto table = vtkSmartPointer<vtkTable>::New();
    auto x = vtkSmartPointer<vtkFloatArray>::New();
    auto y = vtkSmartPointer<vtkFloatArray>::New();
    x->SetName("angle");
    y->SetName(style.flag.c_str());
    for (const auto& p : input.points) {
      if (p.flag != style.flag) continue;
      const Eigen::Vector2d d = p.pixel - input.fitted_px.centre;
      x->InsertNextValue(static_cast<float>(DegFromRad(DrawnPositionAngleRad(d, input.half_turn))));
      y->InsertNextValue(static_cast<float>(std::clamp(p.residual_m, -range, range)));
    }
    if (x->GetNumberOfTuples() == 0) continue;
    table->AddColumn(x);
    table->AddColumn(y);
    vtkPlot* plot = chart->AddPlot(vtkChart::POINTS);
    plot->SetInputData(table, 0, 1);
    plot->SetColor(static_cast<unsigned char>(255 * style.colour.r), static_cast<unsigned char>(255 * style.colour.g),
                   static_cast<unsigned char>(255 * style.colour.b), 255);
    static_cast<vtkPlotPoints*>(plot)->SetMarkerSize(style.flag == "kept" ? 2.0f : 4.0f);
  }
  auto scene2d = vtkSmartPointer<vtkContextScene>::New();
  scene2d->AddItem(chart);
  auto actor = vtkSmartPointer<vtkContextActor>::New();
  actor->SetScene(scene2d);
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(0.0, 0.0, 0.0);
  renderer->AddActor(actor);
  scene2d->SetRenderer(renderer);
  return renderer;
}

namespace {

// Renders the window offscreen and writes it to o.screenshot.
int WriteScreenshot(vtkRenderWindow* window, const ViewOptions& o, const DisplayGuard& display) {
  window->SetOffScreenRendering(1);
  window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->SetInputBufferTypeToRGB();
  grab->Update();
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName((o.write_to.empty() ? o.screenshot : o.write_to).c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0) throw InputError(o.screenshot + ": cannot write the screenshot");
  std::cout << "wrote " << o.screenshot << " (" << o.width_px << " x " << o.height_px << ")"
            << (display.started_xvfb() ? ", rendered on a private Xvfb " + display.display() : "") << "\n";
  return 0;
}

// Prints the edge point nearest to a display position of the main view.
void PrintPointNear(const DiskScene& scene, const DiskSceneInput& input, const int* display_xy) {
  vtkRenderer* ren = scene.renderer;
  ren->SetDisplayPoint(display_xy[0], display_xy[1], 0);
  ren->DisplayToWorld();
  const double* wp = ren->GetWorldPoint();
  const Eigen::Vector2d at(wp[0] / wp[3], -wp[1] / wp[3]);
  const ScenePoint* best = nullptr;
  double best_d = 1e300;
  for (const auto& p : input.points) {
    const double d = (p.pixel - at).squaredNorm();
    if (d < best_d) best_d = d, best = &p;
  }
  if (best)
    std::printf("point at column %.3f, line %.3f: flag %s, residual %.1f m (%.2f px from the mouse)\n", best->pixel.x(),
                best->pixel.y(), best->flag.c_str(), best->residual_m, std::sqrt(best_d));
  std::fflush(stdout);
}

// The image interaction style, plus a callback for a click (press and
// release within 3 px). A subclass because the style grabs the event focus
// between press and release, so an observer would never see the release.
class ClickImageStyle : public vtkInteractorStyleImage {
 public:
  static ClickImageStyle* New();
  vtkTypeMacro(ClickImageStyle, vtkInteractorStyleImage) std::function<void(const int*)> on_click;
  void OnLeftButtonDown() override {
    const int* pos = this->Interactor->GetEventPosition();
    press_[0] = pos[0];
    press_[1] = pos[1];
    vtkInteractorStyleImage::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override {
    vtkInteractorStyleImage::OnLeftButtonUp();
    const int* pos = this->Interactor->GetEventPosition();
    if (on_click && std::abs(pos[0] - press_[0]) <= 3 && std::abs(pos[1] - press_[1]) <= 3) on_click(pos);
  }

 private:
  int press_[2] = {0, 0};
};
vtkStandardNewMacro(ClickImageStyle)

}  // namespace

int RenderOrInteract(vtkRenderWindow* window, const ViewOptions& o, const DisplayGuard& display) {
  if (!o.screenshot.empty()) return WriteScreenshot(window, o, display);
  auto interactor = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  interactor->SetRenderWindow(window);
  std::cout << "q quits\n";
  window->Render();
  interactor->Start();
  return 0;
}

int ShowTargetScene(const TargetSceneInput& input, const ViewOptions& o) {
  DisplayGuard display(o.screenshot.empty() ? DisplayUse::kWindow : DisplayUse::kOffscreen);  // before any VTK window
  TargetScene scene = BuildTargetScene(input);
  scene.text->GetTextProperty()->SetFontSize(std::max(9, o.height_px / 60));
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetMultiSamples(0);
  window->SetSize(o.width_px, o.height_px);
  window->SetWindowName("limbus: target geolocation");
  const ViewLayout layout = LayoutTargetView(o.width_px, o.height_px);
  for (const auto& [name, renderer] : {std::pair{"overview", scene.overview}, {"zoom", scene.zoom}}) {
    const auto vp = layout.Find(name)->VtkViewport(o.width_px, o.height_px);
    renderer->SetViewport(vp[0], vp[1], vp[2], vp[3]);
    window->AddRenderer(renderer);
  }
  if (!o.layout_to.empty()) WriteLayout(o.layout_to, LayoutJson(layout, o.width_px, o.height_px));
  if (!o.screenshot.empty()) return WriteScreenshot(window, o, display);
  auto interactor = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  interactor->SetRenderWindow(window);
  auto style = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();
  interactor->SetInteractorStyle(style);
  std::cout << "drag to rotate, right-drag or wheel to zoom, shift-drag to pan (in either half); q quits\n";
  window->Render();
  interactor->Start();
  return 0;
}

namespace {

// A parallel-projection camera looking down -z at a world point; `half_turn`:
// the view turned half a turn about it (the image's last row at the top).
void AimParallel(vtkRenderer* r, const Eigen::Vector2d& centre_world, double half_height, bool half_turn = false) {
  vtkCamera* camera = r->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(centre_world.x(), centre_world.y(), 0.0);
  camera->SetPosition(centre_world.x(), centre_world.y(), 1000.0);
  camera->SetViewUp(0, half_turn ? -1 : 1, 0);
  camera->SetParallelScale(half_height);
  r->ResetCameraClippingRange();
}

// The magnified limb insets, each in its rectangle of the layout (the scene's actors at pixel scale).
void AddInsetRenderers(vtkRenderWindow* window, const DiskScene& scene, const ViewLayout& layout, const ViewOptions& o,
                       bool half_turn) {
  for (std::size_t i = 0; i < scene.insets.size(); ++i) {
    const PixelRect* rect = layout.Find("inset" + std::to_string(i));
    if (!rect) continue;
    auto r = vtkSmartPointer<vtkRenderer>::New();
    const auto vp = rect->VtkViewport(o.width_px, o.height_px);
    r->SetViewport(vp[0], vp[1], vp[2], vp[3]);
    r->SetBackground(0.12, 0.12, 0.16);
    if (scene.image_actor) r->AddActor(scene.image_actor);
    for (const auto& [name, actor] : scene.layer_actors) r->AddActor(actor);
    auto label = vtkSmartPointer<vtkTextActor>::New();
    label->SetInput(scene.insets[i].label.c_str());
    label->GetTextProperty()->SetFontSize(layout.font_px);
    label->GetTextProperty()->SetColor(1, 1, 1);
    label->SetPosition(4, 4);
    r->AddActor2D(label);
    const Eigen::Vector2d c = scene.insets[i].centre_px;
    // +-6 px tall: pixels, points and both ellipses at pixel scale.
    AimParallel(r, {c.x(), -c.y()}, 6.0, half_turn);
    window->AddRenderer(r);  // the window keeps a reference
  }
}

// A panel renderer: a dark background in the layout's rectangle.
vtkSmartPointer<vtkRenderer> PanelRenderer(vtkRenderWindow* window, const PixelRect& rect, const ViewOptions& o) {
  auto r = vtkSmartPointer<vtkRenderer>::New();
  const auto vp = rect.VtkViewport(o.width_px, o.height_px);
  r->SetViewport(vp[0], vp[1], vp[2], vp[3]);
  r->SetBackground(0.02, 0.02, 0.04);
  window->AddRenderer(r);
  return r;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += line + "\n";
  return text;
}

// The text panel: the report's lines in white from the top, then its
// warnings and implausibility verdicts in orange, wrapped and sized to fit.
void FillTextPanel(vtkRenderer* r, DiskScene& scene, const std::vector<std::string>& lines, const PixelRect& rect,
                   int font_px) {
  std::vector<std::string> plain, alerts, wrapped;
  for (const auto& line : lines)
    (line.rfind("warning:", 0) == 0 || line.rfind("IMPLAUSIBLE:", 0) == 0 ? alerts : plain).push_back(line);
  std::vector<std::string> all = plain;
  all.insert(all.end(), alerts.begin(), alerts.end());
  const int font = FitTextToRect(all, rect, font_px, &wrapped);
  const int columns = TextColumns(rect, font);
  const std::vector<std::string> top = WrapLines(plain, columns), bottom = WrapLines(alerts, columns);
  scene.text->SetInput(Joined(top).c_str());
  vtkTextProperty* tp = scene.text->GetTextProperty();
  tp->SetFontSize(font);
  tp->SetVerticalJustificationToTop();
  scene.text->SetPosition(6, rect.height() - 4);
  r->AddActor2D(scene.text);
  if (bottom.empty()) return;
  auto warn = vtkSmartPointer<vtkTextActor>::New();
  warn->SetInput(Joined(bottom).c_str());
  warn->GetTextProperty()->ShallowCopy(tp);
  warn->GetTextProperty()->SetColor(1.0, 0.6, 0.2);
  warn->SetPosition(6, rect.height() - 4 - static_cast<int>(std::lround(1.2 * font * static_cast<double>(top.size()))));
  r->AddActor2D(warn);
}

// The interactive window: keys toggle layers, a click or 'p' prints the point under the mouse.
int RunDiskInteractor(vtkRenderWindow* window, DiskScene& scene, const DiskSceneInput& input) {
  auto interactor = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  interactor->SetRenderWindow(window);
  auto style = vtkSmartPointer<ClickImageStyle>::New();
  interactor->SetInteractorStyle(style);
  struct Context {
    DiskScene* scene;
    const DiskSceneInput* input;
    vtkRenderWindow* window;
  } ctx{&scene, &input, window};
  // A click (press and release within 3 px) prints the point under it; a
  // drag keeps its usual meaning (window/level in an image view).
  style->on_click = [&ctx](const int* display_xy) { PrintPointNear(*ctx.scene, *ctx.input, display_xy); };
  auto keys = vtkSmartPointer<vtkCallbackCommand>::New();
  keys->SetClientData(&ctx);
  keys->SetCallback([](vtkObject* caller, unsigned long, void* data, void*) {
    auto* c = static_cast<Context*>(data);
    auto* iren = static_cast<vtkRenderWindowInteractor*>(caller);
    const std::string key = iren->GetKeySym() ? iren->GetKeySym() : "";
    static const std::map<std::string, std::vector<std::string>> layers = {
        {"1", {"fitted", "fitted_centre", "geometric_fit"}},
        {"2", {"reference", "reference_centre"}},
        {"3", {"correction", "correction_sigma"}},
        {"4", {"kept"}},
        {"5", {"segmentation"}},
        {"6", {"radius16"}},
        {"7", {"circle17"}},
        {"8", {"fourier18"}}};
    if (const auto it = layers.find(key); it != layers.end()) {
      for (const auto& name : it->second) {
        auto& a = c->scene->layer_actors.at(name);
        a->SetVisibility(!a->GetVisibility());
      }
    } else if (key == "9") {
      c->scene->legend->SetVisibility(!c->scene->legend->GetVisibility());
    } else if (key == "0") {
      c->scene->text->SetVisibility(!c->scene->text->GetVisibility());
    } else if (key == "o") {
      for (auto& [name, actor] : c->scene->overlay_actors) actor->SetVisibility(!actor->GetVisibility());
    } else if (key == "p") {
      PrintPointNear(*c->scene, *c->input, iren->GetEventPosition());
    } else {
      return;
    }
    c->window->Render();
  });
  interactor->AddObserver(vtkCommand::KeyPressEvent, keys);
  std::cout << "keys: 1 fitted, 2 reference, 3 correction vector, 4 kept, 5-8 rejected by segmentation/(16)/(17)/(18), "
               "9 legend, 0 text, o overlays; click (or p): print the point under the mouse; drag to pan/zoom as in "
               "any VTK image view\n";
  window->Render();
  interactor->Start();
  return 0;
}

}  // namespace

int ShowDiskScene(const DiskSceneInput& input, const ViewOptions& o) {
  DisplayGuard display(o.screenshot.empty() ? DisplayUse::kWindow : DisplayUse::kOffscreen);  // before any VTK window
  const PluginRegistry plugins = PluginRegistry::LoadDefault();
  for (const auto& r : plugins.rejected())
    std::cerr << "limbus: plugin rejected: " << r.path << ": " << r.reason << "\n";
  std::vector<std::string> overlay_names = o.default_overlays ? plugins.DefaultOverlays() : std::vector<std::string>{};
  overlay_names.insert(overlay_names.end(), o.overlays.begin(), o.overlays.end());
  const std::vector<OverlayResult> overlays =
      RunOverlays(input, plugins, overlay_names);  // InputError before any window
  DiskScene scene = BuildDiskScene(input);
  AddOverlaysToScene(scene, overlays);
  // Without the image (it could not be read), frame the reference ellipse from pixel (0, 0).
  const Ellipse& ref = input.reference_px;
  const int cols =
      input.image.empty() ? static_cast<int>(std::ceil(ref.centre.x() + 1.1 * ref.semi_major)) + 1 : input.image.cols;
  const int rows =
      input.image.empty() ? static_cast<int>(std::ceil(ref.centre.y() + 1.1 * ref.semi_major)) + 1 : input.image.rows;
  const ViewLayout layout = LayoutDiskView(o.width_px, o.height_px, cols, rows, static_cast<int>(scene.insets.size()));
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetMultiSamples(0);
  window->SetSize(o.width_px, o.height_px);
  window->SetWindowName("limbus: disk result");
  // The image in a viewport of its own aspect ratio; the camera frames it exactly.
  const PixelRect& image_rect = *layout.Find("image");
  const auto vp = image_rect.VtkViewport(o.width_px, o.height_px);
  scene.renderer->SetViewport(vp[0], vp[1], vp[2], vp[3]);
  window->AddRenderer(scene.renderer);
  const double aspect = static_cast<double>(image_rect.width()) / image_rect.height();
  AimParallel(scene.renderer, {0.5 * (cols - 1), -0.5 * (rows - 1)}, 0.5 * std::max<double>(rows, cols / aspect),
              input.half_turn);
  // Text, legend and the residual chart in their own panels, never over the image.
  // The text: what the text lines say (the lines already end with the plugins' own lines).
  std::string text = scene.text->GetInput() ? scene.text->GetInput() : "";
  std::vector<std::string> lines;
  for (std::size_t at = 0, next; at < text.size(); at = next + 1) {
    next = text.find('\n', at);
    if (next == std::string::npos) next = text.size();
    lines.push_back(text.substr(at, next - at));
  }
  FillTextPanel(PanelRenderer(window, *layout.Find("text"), o), scene, lines, *layout.Find("text"), layout.font_px);
  PanelRenderer(window, *layout.Find("legend"), o)->AddActor2D(scene.legend);
  vtkSmartPointer<vtkRenderer> chart_renderer = ResidualChartRenderer(input, o);
  const auto cvp = layout.Find("chart")->VtkViewport(o.width_px, o.height_px);
  chart_renderer->SetViewport(cvp[0], cvp[1], cvp[2], cvp[3]);
  window->AddRenderer(chart_renderer);
  AddInsetRenderers(window, scene, layout, o, input.half_turn);
  if (!o.layout_to.empty()) WriteLayout(o.layout_to, LayoutJson(layout, o.width_px, o.height_px));
  if (!o.screenshot.empty()) return WriteScreenshot(window, o, display);

  return RunDiskInteractor(window, scene, input);
}

}  // namespace limbus::app
