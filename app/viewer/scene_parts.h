// Pieces both viewer scenes build from: a flat-coloured, unlit actor and a
// legend box of coloured squares.
#pragma once

#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkLegendBoxActor.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

namespace limbus::app {

struct SceneColour {
  double r, g, b;
};

// One colour, no lighting, no scalar colouring.
vtkSmartPointer<vtkActor> FlatActor(vtkPolyData* poly, const SceneColour& colour, double line_width = 1.0,
                                    double point_size = 1.0);

struct LegendEntry {
  std::string text;
  SceneColour colour;
};

// A legend of filled squares on a translucent black box, placed in normalised
// viewport coordinates: lower-left (x, y), size (width, height).
vtkSmartPointer<vtkLegendBoxActor> MakeLegend(const std::vector<LegendEntry>& entries, double x, double y, double width,
                                              double height);

}  // namespace limbus::app
