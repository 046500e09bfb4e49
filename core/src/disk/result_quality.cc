#include "limbus/disk/result_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "limbus/disk/segmentation.h"

namespace limbus {

std::string ToString(EdgeType edge) { return edge == EdgeType::kMasked ? "masked" : "limb"; }

EdgeClassification ClassifyEdge(const cv::Mat& image, const std::vector<EdgePointRecord>& points,
                                const Eigen::Vector2d& centre_px) {
  EdgeClassification out;
  const bool sixteen = image.depth() == CV_16U;
  auto value = [&](const Eigen::Vector2d& at, double* v) {
    const int x = NearestPixelIndex(at.x()), y = NearestPixelIndex(at.y());
    if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) return false;
    *v = sixteen ? image.ptr<std::uint16_t>(y)[x] : image.ptr<std::uint8_t>(y)[x];
    return true;
  };
  // Per tested point: the four outward pixels and the three inward ones.
  struct Samples {
    double out[4], in_edge, in2, in3;
  };
  std::vector<Samples> tested;
  double fill = std::numeric_limits<double>::infinity();
  // Every stride-th kept point, 2000 to 4000 of them (all of fewer than 4000): a
  // share of 2000 points has a standard error of at most 1.1 % against the 60 %
  // test, and each point costs seven scattered reads of the image.
  const auto kept = static_cast<std::size_t>(
      std::count_if(points.begin(), points.end(), [](const EdgePointRecord& p) { return p.flag == PointFlag::kKept; }));
  const std::size_t stride = std::max<std::size_t>(1, kept / 2000);
  std::size_t seen = 0;
  for (const auto& p : points) {
    if (p.flag != PointFlag::kKept || seen++ % stride != 0) continue;
    const Eigen::Vector2d radial = p.pixel - centre_px;
    if (radial.norm() < 1.0) continue;
    const Eigen::Vector2d u = radial.normalized();
    Samples s{};
    bool ok = true;
    const double steps[4] = {0.5, 1.0, 2.0, 3.0};
    for (int k = 0; k < 4; ++k) ok = ok && value(p.pixel + steps[k] * u, &s.out[k]);
    ok = ok && value(p.pixel - 0.5 * u, &s.in_edge) && value(p.pixel - 2.0 * u, &s.in2) &&
         value(p.pixel - 3.0 * u, &s.in3);
    if (!ok) continue;
    tested.push_back(s);
    fill = std::min({fill, s.out[0], s.out[1], s.out[2], s.out[3]});
  }
  long long masked = 0;
  for (const Samples& s : tested) {
    const bool outside_fill = s.out[0] == fill && s.out[1] == fill && s.out[2] == fill && s.out[3] == fill;
    const double disk = std::max(s.in2, s.in3) - fill;
    if (outside_fill && disk > 0.0 && s.in_edge - fill >= 0.6 * disk) ++masked;
  }
  out.tested = static_cast<long long>(tested.size());
  out.masked_share = out.tested > 0 ? static_cast<double>(masked) / static_cast<double>(out.tested) : 0.0;
  out.edge = out.tested > 0 && out.masked_share >= 0.6 ? EdgeType::kMasked : EdgeType::kLimb;
  return out;
}

}  // namespace limbus
