// The disk-result scene: the image in grey (window/level from its histogram),
// the fitted and the reference ellipse, both centres and the magnified
// correction vector, edge points coloured by the rule that kept or rejected
// them, a legend and a text panel (each placed by viewer/layout.h in its own
// viewport when shown). Built from plain data (a report and its
// points), so tests can check the scene's geometry without a display.
//
// World coordinates: column m at x = m, line n at y = -n, so the image shows
// as stored in the file (line 0 at the top).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkImageActor.h>
#include <vtkLegendBoxActor.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "limbus/geometry/conic.h"
#include "viewer/scene_input.h"
#include "viewer/scene_parts.h"

namespace limbus::app {

// One layer per edge-point flag, in legend order.
struct PointLayerStyle {
  std::string flag;   // as in the points CSV: kept, segmentation, radius16, circle17, fourier18
  std::string label;  // legend text
  SceneColour colour;
};
const std::vector<PointLayerStyle>& PointLayerStyles();

struct DiskScene {
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkImageActor> image_actor;
  double window = 1.0, level = 0.5;  // grey mapping
  vtkSmartPointer<vtkPolyData> fitted_ellipse, reference_ellipse, correction_vector;
  vtkSmartPointer<vtkPolyData> geometric_fit_curve;  // null: the report has no geometric fit's ellipse
  double correction_magnification = 1.0;
  std::map<std::string, vtkSmartPointer<vtkPolyData>> points;     // by flag
  std::map<std::string, vtkSmartPointer<vtkActor>> layer_actors;  // "fitted", "reference", "correction", flags
  // Plugin overlays, by overlay name: on the full view only (at the insets'
  // pixel scale they would hide what the insets are for).
  std::map<std::string, vtkSmartPointer<vtkActor>> overlay_actors;
  // Magnified views of the limb where sub-pixel differences show: four kept
  // points spread along the arc the points cover, labelled by position angle
  // (viewer/layout.h SpreadInsets), and the kept point with the largest
  // residual (pixel coordinates).
  struct Inset {
    std::string label;
    Eigen::Vector2d centre_px;
  };
  std::vector<Inset> insets;
  vtkSmartPointer<vtkLegendBoxActor> legend;
  vtkSmartPointer<vtkTextActor> text;
  std::vector<std::string> legend_entries;
};

DiskScene BuildDiskScene(const DiskSceneInput& input);

// Window and level that map the 0.5 % and 99.8 % points of the histogram to black and white.
std::pair<double, double> WindowLevelFromHistogram(const cv::Mat& image);

}  // namespace limbus::app
