#include "limbus/disk/result_quality.h"

#include <cmath>

namespace limbus {

std::string ToString(EdgeType edge) { return edge == EdgeType::kMasked ? "masked" : "limb"; }

EdgeClassification ClassifyEdge(const cv::Mat& image, const std::vector<EdgePointRecord>& points,
                                const Eigen::Vector2d& centre_px) {
  EdgeClassification out;
  double fill = 0.0;
  cv::minMaxLoc(image, &fill, nullptr);
  auto value = [&](const Eigen::Vector2d& at, double* v) {
    const long x = std::lround(at.x()), y = std::lround(at.y());
    if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) return false;
    *v = image.depth() == CV_16U ? image.at<std::uint16_t>(static_cast<int>(y), static_cast<int>(x))
                                 : image.at<std::uint8_t>(static_cast<int>(y), static_cast<int>(x));
    return true;
  };
  long long masked = 0;
  for (const auto& p : points) {
    if (p.flag != PointFlag::kKept) continue;
    const Eigen::Vector2d radial = p.pixel - centre_px;
    if (radial.norm() < 1.0) continue;
    const Eigen::Vector2d u = radial.normalized();
    bool outside_fill = true, ok = true;
    for (const double t : {0.5, 1.0, 2.0, 3.0}) {
      double v = 0.0;
      ok = ok && value(p.pixel + t * u, &v);
      outside_fill = outside_fill && v == fill;
    }
    double in_edge = 0.0, in2 = 0.0, in3 = 0.0;
    ok = ok && value(p.pixel - 0.5 * u, &in_edge) && value(p.pixel - 2.0 * u, &in2) && value(p.pixel - 3.0 * u, &in3);
    if (!ok) continue;
    ++out.tested;
    const double disk = std::max(in2, in3) - fill;
    if (outside_fill && disk > 0.0 && in_edge - fill >= 0.6 * disk) ++masked;
  }
  out.masked_share = out.tested > 0 ? static_cast<double>(masked) / static_cast<double>(out.tested) : 0.0;
  out.edge = out.tested > 0 && out.masked_share >= 0.6 ? EdgeType::kMasked : EdgeType::kLimb;
  return out;
}

}  // namespace limbus
