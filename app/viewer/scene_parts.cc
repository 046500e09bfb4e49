#include "viewer/scene_parts.h"

#include <vtkCoordinate.h>
#include <vtkGlyphSource2D.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>

namespace limbus::app {

vtkSmartPointer<vtkActor> FlatActor(vtkPolyData* poly, const SceneColour& c, double line_width, double point_size) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(c.r, c.g, c.b);
  actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
  actor->GetProperty()->SetPointSize(static_cast<float>(point_size));
  actor->GetProperty()->LightingOff();
  return actor;
}

vtkSmartPointer<vtkLegendBoxActor> MakeLegend(const std::vector<LegendEntry>& entries, double x, double y, double width,
                                              double height) {
  auto legend = vtkSmartPointer<vtkLegendBoxActor>::New();
  legend->SetNumberOfEntries(static_cast<int>(entries.size()));
  auto square = vtkSmartPointer<vtkGlyphSource2D>::New();
  square->SetGlyphTypeToSquare();
  square->FilledOn();
  square->Update();
  for (size_t i = 0; i < entries.size(); ++i) {
    double rgb[3] = {entries[i].colour.r, entries[i].colour.g, entries[i].colour.b};
    legend->SetEntry(static_cast<int>(i), square->GetOutput(), entries[i].text.c_str(), rgb);
  }
  legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPositionCoordinate()->SetValue(x, y);
  legend->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPosition2Coordinate()->SetValue(width, height);
  legend->UseBackgroundOn();
  legend->SetBackgroundColor(0.0, 0.0, 0.0);
  legend->SetBackgroundOpacity(0.6);
  return legend;
}

}  // namespace limbus::app
