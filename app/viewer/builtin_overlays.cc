// The built-in plugin "limbus.builtin": overlays and analyses that ship with
// the app, written against the same C descriptor as external plugins.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "limbus/conventions.h"
#include "viewer/plugins.h"

namespace limbus::app {
namespace {

// Radial whiskers: from each kept point along the radius, length the
// residual magnified so that 3 RMS is 4 % of the semi-major axis; outward
// residuals orange, inward cyan. Shows where along the limb the fit is off.
int DrawResidualWhiskers(const limbus_disk_view* v, const limbus_overlay_sink* sink, char* error, size_t error_size) {
  double sum = 0.0;
  size_t kept = 0;
  for (size_t i = 0; i < v->point_count; ++i)
    if (std::strcmp(v->points[i].flag, "kept") == 0) sum += v->points[i].residual_m * v->points[i].residual_m, ++kept;
  if (kept == 0) {
    std::snprintf(error, error_size, "no kept points");
    return 1;
  }
  const double rms = std::sqrt(sum / static_cast<double>(kept));
  const double px_per_m = rms > 0.0 ? 0.04 * v->fitted.semi_major_px / (3.0 * rms) : 0.0;
  static const double kOut[3] = {1.0, 0.55, 0.1}, kIn[3] = {0.2, 0.85, 1.0};
  // At most ~2000 whiskers: every k-th kept point.
  const size_t step = std::max<size_t>(1, kept / 2000);
  size_t n = 0;
  for (size_t i = 0; i < v->point_count; ++i) {
    const limbus_edge_point& p = v->points[i];
    if (std::strcmp(p.flag, "kept") != 0 || (n++ % step) != 0) continue;
    const double dx = p.column - v->fitted.centre_column, dy = p.line - v->fitted.centre_line;
    const double r = std::hypot(dx, dy);
    if (r <= 0.0) continue;
    const double len = p.residual_m * px_per_m;
    const double xy[4] = {p.column, p.line, p.column + len * dx / r, p.line + len * dy / r};
    sink->add_polyline(sink->context, xy, 2, 0, p.residual_m >= 0.0 ? kOut : kIn, 1.0);
  }
  char line[160];
  std::snprintf(line, sizeof line, "whiskers: residual x %.3g px/km (3 rms = %.0f m = 4 %% of the radius)",
                px_per_m * 1000.0, 3.0 * rms);
  sink->add_text(sink->context, line);
  return 0;
}

// Coverage of the limb by kept points in 10-degree sectors of position
// angle, and the largest gap: how much of the limb the fit stands on.
int LimbCoverage(const limbus_disk_view* v, const limbus_overlay_sink* sink, char*, size_t) {
  std::vector<int> sectors(36, 0);
  for (size_t i = 0; i < v->point_count; ++i) {
    const limbus_edge_point& p = v->points[i];
    if (std::strcmp(p.flag, "kept") != 0) continue;
    const double a = std::atan2(-(p.line - v->fitted.centre_line), p.column - v->fitted.centre_column);
    if (!std::isfinite(a)) continue;  // a point or centre that is not a number has no sector
    const int s = std::clamp(static_cast<int>(std::floor((a + kPi) / (2.0 * kPi) * 36.0)), 0, 35);
    ++sectors[static_cast<size_t>(s)];
  }
  int covered = 0, gap = 0, run = 0;
  for (int k = 0; k < 72; ++k) {  // twice round, for a gap across -180/180
    if (sectors[static_cast<size_t>(k % 36)] == 0) {
      gap = std::max(gap, std::min(++run, 36));
    } else {
      run = 0;
    }
    if (k < 36 && sectors[static_cast<size_t>(k)] > 0) ++covered;
  }
  char line[160];
  std::snprintf(line, sizeof line, "coverage: kept points in %d of 36 sectors of 10 deg, largest gap %d deg", covered,
                gap * 10);
  sink->add_text(sink->context, line);
  return 0;
}

const limbus_overlay kOverlays[] = {
    {"limbus.residual-whiskers", "radial residual of each kept point, magnified", LIMBUS_OVERLAY, DrawResidualWhiskers},
    {"limbus.limb-coverage", "share of the limb covered by kept points, largest gap", LIMBUS_ANALYSIS, LimbCoverage},
};
const limbus_plugin_descriptor kDescriptor = {LIMBUS_PLUGIN_ABI_VERSION, "limbus.builtin", "1", 2, kOverlays};

}  // namespace

const limbus_plugin_descriptor* BuiltinPluginDescriptor() { return &kDescriptor; }

}  // namespace limbus::app
