#include "limbus/common/statistics.h"

#include <algorithm>
#include <cmath>

namespace limbus {

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

CentreAndScale RobustCentreAndScale(std::vector<double> v, const CentreAndScale& fallback) {
  if (v.empty()) return fallback;
  CentreAndScale out;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  out.centre = *mid;
  for (double& x : v) x = std::abs(x - out.centre);
  std::nth_element(v.begin(), mid, v.end());
  out.scale = 1.4826 * *mid;
  return out;
}

CentreAndScale MeanAndDeviationOfFinite(const std::vector<double>& v) {
  double s = 0, s2 = 0;
  int k = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, s2 += x * x, ++k;
  CentreAndScale out;
  out.centre = k ? s / k : 0;
  out.scale = k > 1 ? std::sqrt(std::max(0.0, s2 / k - out.centre * out.centre)) : 0;
  return out;
}

double RobustVarianceAboveNoise(const std::vector<double>& in_order, std::size_t lag) {
  if (lag == 0 || in_order.size() < lag + 10) return 0.0;
  std::vector<double> d;
  d.reserve(in_order.size() - lag);
  for (std::size_t i = lag; i < in_order.size(); ++i) d.push_back(in_order[i] - in_order[i - lag]);
  const double s = RobustCentreAndScale(in_order, {}).scale, sd = RobustCentreAndScale(d, {}).scale;
  return std::max(0.0, s * s - 0.5 * sd * sd);
}

}  // namespace limbus
