// The target-geolocation scene (paper 001): the camera positions along the
// track and the rays to the target, coloured by each ray's whitened residual
// (overview, kilometres), and around the target (metres) each method's
// estimate, the truth and the optimal estimator's error ellipsoid, with the
// rays where they pass the target. Built from plain data, so tests can check
// it without a display. Coordinates: local east, north, up at the reference
// point (the optimal estimate, else the first estimate), on WGS84.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <vtkActor.h>
#include <vtkLegendBoxActor.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "limbus/io/target_observations.h"
#include "viewer/scene_input.h"

namespace limbus::app {

struct TargetScene {
  vtkSmartPointer<vtkRenderer> overview, zoom;
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // reference point, J
  Eigen::Matrix3d enu_from_ecef = Eigen::Matrix3d::Identity();
  vtkSmartPointer<vtkPolyData> track, rays, near_rays, ellipsoid;  // rays: one line per ray, cell scalar = residual
  std::map<std::string, Eigen::Vector3d> marker_enu_m;             // estimates and "truth", local metres
  double zoom_half_width_m = 0.0;
  vtkSmartPointer<vtkScalarBarActor> scalar_bar;
  vtkSmartPointer<vtkLegendBoxActor> legend;
  vtkSmartPointer<vtkTextActor> text;
  std::vector<std::string> legend_entries;
};

// Throws InputError when the input has no rays or no estimate.
TargetScene BuildTargetScene(const TargetSceneInput& input);

}  // namespace limbus::app
