#include "simulation/earth_surface.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "limbus/conventions.h"

namespace limbus::internal {
namespace {

constexpr double kEarthRadiusKm = 6371.0;

std::uint64_t Mix(std::uint64_t z) {  // splitmix64's finaliser
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Value in [0, 1) at an integer lattice point of one octave.
double Lattice(std::uint64_t seed, std::int64_t i, std::int64_t j, std::int64_t k) {
  std::uint64_t h = Mix(seed ^ static_cast<std::uint64_t>(i));
  h = Mix(h ^ static_cast<std::uint64_t>(j));
  h = Mix(h ^ static_cast<std::uint64_t>(k));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// Trilinear value noise with quintic fade, in [0, 1).
double ValueNoise(std::uint64_t seed, const Eigen::Vector3d& p) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy), k = static_cast<std::int64_t>(fz);
  const double u = Fade(p.x() - fx), v = Fade(p.y() - fy), w = Fade(p.z() - fz);
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double x00 = lerp(Lattice(seed, i, j, k), Lattice(seed, i + 1, j, k), u);
  const double x10 = lerp(Lattice(seed, i, j + 1, k), Lattice(seed, i + 1, j + 1, k), u);
  const double x01 = lerp(Lattice(seed, i, j, k + 1), Lattice(seed, i + 1, j, k + 1), u);
  const double x11 = lerp(Lattice(seed, i, j + 1, k + 1), Lattice(seed, i + 1, j + 1, k + 1), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

// Infrared brightness factor of one surface colour (8-bit B, G, R).
float InfraredFromColour(double b, double g, double r) {
  const double lum = (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255.0;
  if (std::min({r, g, b}) > 190.0 && b >= r - 10.0) return 0.6f;      // snow and ice (white, not yellow sand): cold
  if (b > r + 8.0 && b >= g - 8.0) return 0.92f;                      // open water: warm, uniform
  return static_cast<float>(0.78 + 0.22 * std::min(lum / 0.6, 1.0));  // land: bright deserts warmest
}

}  // namespace

cv::Mat SurfaceBrightness(const cv::Mat& image, TextureMap map, bool visible) {
  cv::Mat eight;
  if (image.depth() == CV_16U)
    image.convertTo(eight, CV_8U, 1.0 / 257.0);
  else
    eight = image;
  cv::Mat out;
  if (map == TextureMap::kGrey || eight.channels() == 1) {
    cv::Mat grey;
    if (image.channels() == 3)
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else
      grey = image;
    grey.convertTo(out, CV_32F, grey.depth() == CV_16U ? 1.0 / 65535.0 : 1.0 / 255.0);
    return out;
  }
  out.create(eight.rows, eight.cols, CV_32F);
  for (int y = 0; y < eight.rows; ++y) {
    const auto* in = eight.ptr<cv::Vec3b>(y);
    auto* o = out.ptr<float>(y);
    for (int x = 0; x < eight.cols; ++x) {
      const double b = in[x][0], g = in[x][1], r = in[x][2];
      o[x] = visible ? static_cast<float>((0.2126 * r + 0.7152 * g + 0.0722 * b) / 255.0) : InfraredFromColour(b, g, r);
    }
  }
  return out;
}

CloudField::CloudField(const CloudOptions& options, std::uint64_t seed) : seed_(Mix(seed ^ 0x636c6f756473ULL)) {
  if (!(options.cover > 0.0)) return;
  // Lattice spacing R / f on the unit sphere: from the largest scale down to the smallest.
  base_frequency_ = kEarthRadiusKm / options.largest_km;
  octaves_ = 1;
  while (kEarthRadiusKm / (base_frequency_ * std::ldexp(1.0, octaves_)) > options.smallest_km && octaves_ < 16)
    ++octaves_;
  // The threshold that gives the cover: a quantile of the field on a Fibonacci lattice of the sphere.
  constexpr int kSamples = 20000;
  std::vector<double> values;
  values.reserve(kSamples);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int n = 0; n < kSamples; ++n) {
    const double z = 1.0 - (2.0 * n + 1.0) / kSamples, rho = std::sqrt(1.0 - z * z), phi = golden * n;
    values.push_back(Fractal(Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z)));
  }
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) { return values[static_cast<size_t>(std::clamp(q, 0.0, 1.0) * (kSamples - 1))]; };
  threshold_ = at(1.0 - options.cover);
  soft_width_ = 0.1 * (at(0.84) - at(0.16));  // a tenth of the field's spread: cloud edges a few km wide
}

double CloudField::Fractal(const Eigen::Vector3d& unit) const {
  double sum = 0.0, amplitude = 1.0, norm = 0.0, f = base_frequency_;
  for (int o = 0; o < octaves_; ++o) {
    sum +=
        amplitude * ValueNoise(seed_ + static_cast<std::uint64_t>(o), unit * f + Eigen::Vector3d::Constant(17.0 * o));
    norm += amplitude;
    amplitude *= 0.6;  // a slowly falling spectrum: structure at every scale down to the smallest
    f *= 2.0;
  }
  return sum / norm;
}

double CloudField::Opacity(const Eigen::Vector3d& direction) const {
  if (octaves_ == 0) return 0.0;
  const double v = Fractal(direction.normalized());
  const double t = std::clamp((v - threshold_) / (2.0 * soft_width_) + 0.5, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace limbus::internal
