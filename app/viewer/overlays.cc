#include "viewer/overlays.h"

#include <algorithm>
#include <iostream>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkTextActor.h>
#include <vtkUnsignedCharArray.h>

#include "limbus/common/errors.h"

namespace limbus::app {
namespace {

limbus_ellipse ToC(const Ellipse& e) { return {e.centre.x(), e.centre.y(), e.semi_major, e.semi_minor, e.tilt_rad}; }

// What the sink collects, copied out of the plugin's buffers at each call.
struct Collector {
  vtkSmartPointer<vtkPoints> points = vtkSmartPointer<vtkPoints>::New();
  vtkSmartPointer<vtkCellArray> lines = vtkSmartPointer<vtkCellArray>::New();
  vtkSmartPointer<vtkCellArray> verts = vtkSmartPointer<vtkCellArray>::New();
  vtkSmartPointer<vtkUnsignedCharArray> line_colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  vtkSmartPointer<vtkUnsignedCharArray> vert_colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  double line_width = 1.0, point_size = 1.0;
  int polylines = 0, point_count = 0;
  std::vector<std::string> text;

  Collector() {
    line_colours->SetNumberOfComponents(3);
    vert_colours->SetNumberOfComponents(3);
  }
  static unsigned char Byte(double v) {
    return static_cast<unsigned char>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0) * 255.0 + 0.5);
  }
  vtkIdType Add(double column, double line) { return points->InsertNextPoint(column, -line, 0.2); }
};

void AddPolyline(void* context, const double* xy, size_t n, int closed, const double rgb[3], double width_px) {
  auto* c = static_cast<Collector*>(context);
  if (!xy || n < 2 || !rgb) return;
  std::vector<vtkIdType> ids;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xy[2 * i]) || !std::isfinite(xy[2 * i + 1])) return;  // drop the whole polyline
  }
  for (size_t i = 0; i < n; ++i) ids.push_back(c->Add(xy[2 * i], xy[2 * i + 1]));
  if (closed) ids.push_back(ids.front());
  c->lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  c->line_colours->InsertNextTuple3(Collector::Byte(rgb[0]), Collector::Byte(rgb[1]), Collector::Byte(rgb[2]));
  if (std::isfinite(width_px)) c->line_width = std::clamp(width_px, c->line_width, 10.0);
  ++c->polylines;
}

void AddPoints(void* context, const double* xy, size_t n, const double rgb[3], double size_px) {
  auto* c = static_cast<Collector*>(context);
  if (!xy || !rgb) return;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(xy[2 * i]) || !std::isfinite(xy[2 * i + 1])) continue;
    const vtkIdType id = c->Add(xy[2 * i], xy[2 * i + 1]);
    c->verts->InsertNextCell(1, &id);
    c->vert_colours->InsertNextTuple3(Collector::Byte(rgb[0]), Collector::Byte(rgb[1]), Collector::Byte(rgb[2]));
    ++c->point_count;
  }
  if (std::isfinite(size_px)) c->point_size = std::clamp(size_px, c->point_size, 20.0);
}

void AddText(void* context, const char* line) {
  if (line) static_cast<Collector*>(context)->text.emplace_back(line);
}

}  // namespace

std::vector<OverlayResult> RunOverlays(const DiskSceneInput& input, const PluginRegistry& registry,
                                       const std::vector<std::string>& names) {
  std::vector<limbus_edge_point> points;
  points.reserve(input.points.size());
  for (const auto& p : input.points) points.push_back({p.pixel.x(), p.pixel.y(), p.flag.c_str(), p.residual_m});
  const limbus_disk_view view = {input.image.cols,        input.image.rows, ToC(input.fitted_px),
                                 ToC(input.reference_px), points.size(),    points.data()};
  std::vector<OverlayResult> out;
  for (const std::string& name : names) {
    const limbus_overlay* overlay = registry.FindOverlay(name);
    if (!overlay) {
      std::string known;
      for (const auto& p : registry.loaded())
        for (size_t i = 0; i < p.descriptor->overlay_count; ++i)
          known += std::string(" ") + p.descriptor->overlays[i].name;
      throw InputError("--overlay: no loaded plugin provides \"" + name + "\" (loaded:" + known +
                       "; `limbus plugins` lists them)");
    }
    Collector collector;
    const limbus_overlay_sink sink = {&collector, AddPolyline, AddPoints, AddText};
    char error[512] = {0};
    OverlayResult r;
    r.name = name;
    r.kind = overlay->kind;
    if (overlay->draw(&view, &sink, error, sizeof error) != 0) {
      error[sizeof error - 1] = 0;
      r.error = error[0] ? error : "failed without a message";
      std::cerr << "limbus: overlay " << name << " failed: " << r.error << "\n";
      out.push_back(r);
      continue;
    }
    r.text = collector.text;
    r.polylines = collector.polylines;
    r.points = collector.point_count;
    if (collector.polylines + collector.point_count > 0) {
      r.geometry = vtkSmartPointer<vtkPolyData>::New();
      r.geometry->SetPoints(collector.points);
      r.geometry->SetLines(collector.lines);
      r.geometry->SetVerts(collector.verts);
      // Cell data order: verts first, then lines (vtkPolyData's cell order).
      auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
      colours->SetNumberOfComponents(3);
      colours->SetName("colour");
      for (vtkIdType i = 0; i < collector.vert_colours->GetNumberOfTuples(); ++i)
        colours->InsertNextTuple(collector.vert_colours->GetTuple(i));
      for (vtkIdType i = 0; i < collector.line_colours->GetNumberOfTuples(); ++i)
        colours->InsertNextTuple(collector.line_colours->GetTuple(i));
      r.geometry->GetCellData()->SetScalars(colours);
      auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
      mapper->SetInputData(r.geometry);
      mapper->SetColorModeToDirectScalars();
      mapper->SetScalarModeToUseCellData();
      r.actor = vtkSmartPointer<vtkActor>::New();
      r.actor->SetMapper(mapper);
      r.actor->GetProperty()->SetLineWidth(static_cast<float>(collector.line_width));
      r.actor->GetProperty()->SetPointSize(static_cast<float>(collector.point_size));
      r.actor->GetProperty()->SetLighting(false);
    }
    for (const auto& line : r.text) std::cout << line << "\n";
    out.push_back(r);
  }
  return out;
}

void AddOverlaysToScene(DiskScene& scene, const std::vector<OverlayResult>& overlays) {
  std::string extra;
  for (const auto& o : overlays) {
    if (o.actor) {
      scene.renderer->AddActor(o.actor);
      scene.overlay_actors[o.name] = o.actor;
    }
    for (const auto& line : o.text) extra += line + "\n";
    if (!o.error.empty()) extra += o.name + " failed: " + o.error + "\n";
  }
  if (!extra.empty() && scene.text) scene.text->SetInput((std::string(scene.text->GetInput()) + extra).c_str());
}

}  // namespace limbus::app
