// limbus/disk/result_quality.h -- is the result one an analyst can use? The
// edge's kind (the physical limb, or a provider's mask) and the checks that
// turn an implausible result into a quality error (exit 3) instead of a
// confident wrong number (issue 16).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/disk/limb_edge_points.h"

namespace limbus {

enum class EdgeType { kLimb, kMasked };
std::string ToString(EdgeType edge);  // "limb", "masked"

// A provider's mask sets space to a fill value up to a hard step inside the
// limb: no atmospheric tail, no blur, no pixel part space and part disk. A
// kept point looks masked when, along its radius from `centre_px`, the pixels
// 0.5, 1, 2 and 3 px outward are exactly the fill -- the least value of the
// tested points' outward pixels (a mask's fill is the image's minimum) -- and
// the pixel 0.5 px inward holds at least 60 % of the disk's value 2-3 px
// inward. The edge is masked when at least 60 % of the kept points look so. A
// physical limb fails the first test (the atmosphere's tail, the optics' blur,
// noise); a noise-free area-sampled render passes on about 40 % of its points
// only (where the pixel the limb crosses is more than 60 % covered). 2000 to
// 4000 of the kept points are tested (all of fewer), evenly spaced in `points`.
struct EdgeClassification {
  EdgeType edge = EdgeType::kLimb;
  double masked_share = 0.0;  // of the kept points tested
  long long tested = 0;
};
EdgeClassification ClassifyEdge(const cv::Mat& image, const std::vector<EdgePointRecord>& points,
                                const Eigen::Vector2d& centre_px);

struct ResultQuality {
  bool ok = true;                     // false: exit 3, the errors say why
  std::vector<std::string> errors;    // the result is implausible
  std::vector<std::string> warnings;  // usable, with a caveat
};

}  // namespace limbus
