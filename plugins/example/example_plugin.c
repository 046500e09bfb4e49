/* The example limbus plugin: the template to copy for a new one.
 *
 * It adds one overlay (ticks every 30 deg of position angle across the fitted
 * limb, in the image's pixel coordinates) and one analysis (the RMS residual
 * of the kept edge points per quadrant, as text). Plain C: the interface is
 * C, so a plugin needs no particular C++ compiler or standard library.
 *
 * Build it out of tree against an installed limbus:
 *     cmake -S plugins/example -B build-example -DCMAKE_PREFIX_PATH=/opt/limbus
 *     cmake --build build-example
 *     LIMBUS_PLUGIN_PATH=$PWD/build-example limbus plugins
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "limbus/plugin_api.h"

static const double kPi = 3.14159265358979323846;

/* The point of the ellipse at parameter t, scaled by s about its centre. */
static void EllipsePoint(const limbus_ellipse* e, double t, double s, double* xy) {
  const double c = cos(e->tilt_rad), sn = sin(e->tilt_rad);
  const double u = s * e->semi_major_px * cos(t), v = s * e->semi_minor_px * sin(t);
  xy[0] = e->centre_column + c * u - sn * v;
  xy[1] = e->centre_line + sn * u + c * v;
}

static int DrawLimbTicks(const limbus_disk_view* view, const limbus_overlay_sink* sink, char* error,
                         size_t error_size) {
  static const double kYellow[3] = {1.0, 0.85, 0.2};
  if (!(view->fitted.semi_major_px > 0.0)) {
    snprintf(error, error_size, "the fitted ellipse has no size");
    return 1;
  }
  for (int k = 0; k < 12; ++k) {
    double xy[4];
    const double t = 2.0 * kPi * k / 12.0;
    EllipsePoint(&view->fitted, t, 0.97, xy);
    EllipsePoint(&view->fitted, t, 1.03, xy + 2);
    sink->add_polyline(sink->context, xy, 2, 0, kYellow, 2.0);
  }
  return 0;
}

static int QuadrantRms(const limbus_disk_view* view, const limbus_overlay_sink* sink, char* error, size_t error_size) {
  static const char* kNames[4] = {"east", "north", "west", "south"};
  double sum[4] = {0, 0, 0, 0};
  int count[4] = {0, 0, 0, 0};
  (void)error;
  (void)error_size;
  for (size_t i = 0; i < view->point_count; ++i) {
    const limbus_edge_point* p = &view->points[i];
    if (strcmp(p->flag, "kept") != 0) continue;
    /* Position angle from +column toward -line (north up in a north-up image). */
    const double angle = atan2(-(p->line - view->fitted.centre_line), p->column - view->fitted.centre_column);
    const int q = ((int)floor((angle + kPi / 4.0) / (kPi / 2.0)) + 4) % 4;
    sum[q] += p->residual_m * p->residual_m;
    ++count[q];
  }
  for (int q = 0; q < 4; ++q) {
    char line[128];
    if (count[q] > 0)
      snprintf(line, sizeof line, "example: %s quadrant, %d kept points, rms %.1f m", kNames[q], count[q],
               sqrt(sum[q] / count[q]));
    else
      snprintf(line, sizeof line, "example: %s quadrant, no kept points", kNames[q]);
    sink->add_text(sink->context, line);
  }
  return 0;
}

static const limbus_overlay kOverlays[] = {
    {"example.limb-ticks", "ticks every 30 deg across the fitted limb", LIMBUS_OVERLAY, DrawLimbTicks},
    {"example.quadrant-rms", "RMS residual of the kept points per quadrant", LIMBUS_ANALYSIS, QuadrantRms},
};

static const limbus_plugin_descriptor kDescriptor = {LIMBUS_PLUGIN_ABI_VERSION, "example", "1.0", 2, kOverlays};

#if defined(__GNUC__)
__attribute__((visibility("default")))
#endif
const limbus_plugin_descriptor*
limbus_plugin_entry(void) {
  return &kDescriptor;
}
