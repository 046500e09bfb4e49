#include "limbus/disk/result_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace limbus {

std::string ToString(EdgeType edge) { return edge == EdgeType::kMasked ? "masked" : "limb"; }

EdgeClassification ClassifyEdge(const cv::Mat& image, const std::vector<EdgePointRecord>& points,
                                const Eigen::Vector2d& centre_px) {
  EdgeClassification out;
  auto value = [&](const Eigen::Vector2d& at, double* v) {
    const long x = std::lround(at.x()), y = std::lround(at.y());
    if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) return false;
    *v = image.depth() == CV_16U ? image.at<std::uint16_t>(static_cast<int>(y), static_cast<int>(x))
                                 : image.at<std::uint8_t>(static_cast<int>(y), static_cast<int>(x));
    return true;
  };
  // Per tested point: the four outward pixels and the three inward ones.
  struct Samples {
    double out[4], in_edge, in2, in3;
  };
  std::vector<Samples> tested;
  double fill = std::numeric_limits<double>::infinity();
  for (const auto& p : points) {
    if (p.flag != PointFlag::kKept) continue;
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
