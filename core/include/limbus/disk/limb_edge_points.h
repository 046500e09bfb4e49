// limbus/disk/limb_edge_points.h -- SPEC 1.5: sub-pixel edge points (1)-(3).
//
// Three locators, chosen once per image by EdgeMode:
// - kPaper, the paper's (2)-(3): the bilinear surface of each tetrad that
//   touches the disk, stepped by 0.1 px, at the threshold level b_P;
// - kMarchingSquares: level crossings on the sides of the pixels near the
//   O_d/O_k boundary, at the level halfway between space and the limb;
// - kArea (default): along each such pixel pair within 45 deg of the radius,
//   the summed normalised values of the pair and one pixel each side, which is
//   where the edge of a box-filtered step lies (exact where linear
//   interpolation errs by up to 0.09 px); RefineAreaEdges then normalises by
//   the limb's brightness profile A + B sqrt(depth) instead of one level.
// Every point keeps a flag: kSegmentation where its pixels touch a flagged
// region (or, with local levels, where the local contrast is not a limb's).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/disk/segmentation.h"
#include "limbus/geometry/sensor_model.h"

namespace limbus {

enum class EdgeMode { kPaper, kMarchingSquares, kArea };

enum class PointFlag : std::uint8_t {
  kKept = 0,
  kSegmentation = 1,   // the tetrad touches a region that is neither space nor the disk
  kRadius16 = 2,       // outside the admissible radius range (16)
  kLocalCircle17 = 3,  // local circle direction or radius is anomalous (17)
  kFourier18 = 4,      // far from the low-order Fourier fit of r(phi) (18)
};
inline constexpr PointFlag kAllPointFlags[] = {PointFlag::kKept, PointFlag::kSegmentation, PointFlag::kRadius16,
                                               PointFlag::kLocalCircle17, PointFlag::kFourier18};

// Marching squares and area mode: one global level, or a level per point
// halfway between the space and disk values 3-5 px either side along the
// radius (for lit limbs whose brightness varies, as in visible bands).
enum class LocalLevel { kNever, kVisibleOnly, kAlways };

struct EdgePointRecord {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d aux_m = Eigen::Vector2d::Zero();
  PointFlag flag = PointFlag::kKept;
  double residual_m = 0.0;  // signed distance from the fitted ellipse (> 0 outside)
  // Area mode, after RefineAreaEdges: the point's brightness 2 px inside over
  // its profile's, minus the same 4 px inside -- how much the limb's texture
  // changes over 2 px of depth there (NaN where not measured).
  double radial_contrast = std::numeric_limits<double>::quiet_NaN();
  // Area mode, after RefineAreaEdges: the sector whose profile refined the
  // point (-1: none) and the 1-sigma error, px, that profile's sampling error
  // gives every edge of the sector alike.
  int profile_sector = -1;
  double profile_sigma_px = 0.0;
};

// How far an edge moves, px, when the disk level its area sum is normalised
// by is off by one unit of relative brightness: the edge pixel's mean
// coverage (0.5) and one fully covered pixel of the window.
inline constexpr double kEdgePxPerRelativeLevel = 1.5;

struct EdgePointOptions {
  EdgeMode mode = EdgeMode::kArea;
  double level = 0.0;        // b_n: the global level (b_P in paper mode)
  bool local_level = false;  // marching squares and area mode only
  // With local levels, a point whose local disk-space contrast is below this
  // share of (limb level - space level) is not a limb point.
  double min_local_contrast = 0.5;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // the disk centre the radius is taken from
};

// The pixels an area-mode point was measured from, for RefineAreaEdges.
struct AreaWindow {
  int m = 0, n = 0, dm = 0, dn = 0, first = 0, last = 1;
  bool inside_low = true;  // the disk is toward the lower index
};

struct LimbEdgePoints {
  std::vector<EdgePointRecord> points;
  std::vector<AreaWindow> windows;  // area mode: one per point; otherwise empty
  // After RefineAreaEdges: the relative brightness variation along the limb
  // that is texture, not pixel noise (untextured simulated disks 0-0.005,
  // textured 0.18-0.53, Himawari-8 B11's real limb 0.44); TexturedLimb says
  // whether each point's edge took its own level.
  double texture_share = 0.0;
};

// A limb whose texture share is large enough that each point's edge takes its
// own level: above 0.02 (below, the per-point level's own noise costs more
// than the texture; on untextured quarter disks it moved pitch, roll and the
// size together by up to 0.5"; above, a 2 % brightness change moves an edge by
// ~0.03 px, three times the infrared radial budget).
bool TexturedLimb(double texture_share);

LimbEdgePoints FindLimbEdgePoints(const cv::Mat& image, const Segmentation& segmentation, const ScanStructure& scans,
                                  const EdgePointOptions& options);

// The radiance just inside a limb is lower than a few pixels further in
// (limb darkening in infrared, the Sun's angle in visible bands): near the
// limb both follow L(d) = A + B sqrt(d) at depth d. This fits A and B per
// sector of position angle (`sectors` of 360/sectors deg) from the medians of
// pixels 2 to 6 px inside, the space level from pixels 2 to 6 px outside, and
// redoes each kept area-mode point's sum with the level each pixel's covered
// part really has.
void RefineAreaEdges(LimbEdgePoints& edges, const cv::Mat& image, const Segmentation& seg,
                     const Eigen::Vector2d& centre_px, int sectors);

std::string ToString(EdgeMode mode);   // "paper", "marching-squares", "area"
std::string ToString(PointFlag flag);  // "kept", "segmentation", "radius16", "circle17", "fourier18"
std::optional<EdgeMode> EdgeModeFromString(const std::string& name);
std::optional<PointFlag> PointFlagFromString(const std::string& name);
std::vector<std::pair<std::string, EdgeMode>> EdgeModeNames();

}  // namespace limbus
