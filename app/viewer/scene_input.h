// What the views draw, as plain data (no VTK): a disk result (the image, the
// two ellipses, the edge points with their flags, the text panel) and a
// target solution (the rays, the estimates, the error ellipsoid). The program
// builds these and hands them to the views (viewer/render_module.h); the
// scenes (viewer/disk_scene.h, viewer/target_scene.h) are built from them.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/geometry/conic.h"
#include "limbus/io/target_observations.h"

namespace limbus::app {

struct ScenePoint {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  std::string flag;
  double residual_m = 0.0;
};

// A landmark chip as the view draws it: its coast through the corrected
// navigation and its measured shift.
struct SceneChip {
  std::vector<Eigen::Vector2d> coast_px;  // through the corrected navigation
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero(), shift_px = Eigen::Vector2d::Zero();
  bool accepted = false;
};

struct DiskSceneInput {
  cv::Mat image;  // 8- or 16-bit grey
  Ellipse fitted_px, reference_px;
  std::vector<ScenePoint> points;
  std::vector<std::string> text_lines;
  // The stored image's north is down and its east left (SEVIRI Level 1.5):
  // drawn half a turn round, north up and east right, overlays with it.
  bool half_turn = false;
  std::vector<SceneChip> chips;  // empty: no landmarks measured
  // The geometric fit's ellipse, the curve the points' residuals measure
  // from (an older report has none: not drawn).
  std::optional<Ellipse> geometric_fit_px;
  // The limbs as the report's curves (drawn instead of the ellipses, which
  // are only the closest ellipses to them); empty: the ellipses are drawn.
  std::vector<Eigen::Vector2d> estimate_limb_px, geometric_fit_limb_px, reference_limb_px;
  // The correction vector is drawn only where the shift was measured, with
  // its 1-sigma (column, line) as an ellipse round its tip.
  bool shift_measured = true;
  Eigen::Vector2d shift_sigma_px = Eigen::Vector2d::Zero();
};

struct TargetSceneInput {
  std::vector<Eigen::Vector3d> camera_positions_m;     // J (ECEF)
  std::vector<Eigen::Vector3d> directions;             // unit, target -> camera
  std::vector<double> whitened_residuals;              // per ray; empty when unknown
  std::map<std::string, Eigen::Vector3d> estimates_m;  // by method
  std::optional<Eigen::Vector3d> truth_m;
  std::optional<Eigen::Matrix3d> covariance_m2;  // of the optimal estimate
  std::vector<std::string> text_lines;
};

// From what `limbus targets solve` found (in memory, or read back from its report).
TargetSceneInput TargetSceneInputFromReport(const TargetReport& report);

}  // namespace limbus::app
