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

}  // namespace limbus
