/* Test plugin: loads fine, but its overlay fails with a message; and a
 * second overlay draws a known number of polylines and points. */
#include <stdio.h>

#include "limbus/plugin_api.h"
static int Fail(const limbus_disk_view* v, const limbus_overlay_sink* s, char* error, size_t n) {
  (void)v;
  (void)s;
  snprintf(error, n, "deliberate failure for the test");
  return 7;
}
static int Cross(const limbus_disk_view* v, const limbus_overlay_sink* s, char* error, size_t n) {
  static const double kRed[3] = {1, 0, 0};
  const double cx = v->fitted.centre_column, cy = v->fitted.centre_line;
  const double h[4] = {cx - 10, cy, cx + 10, cy}, w[4] = {cx, cy - 10, cx, cy + 10};
  const double dots[6] = {cx, cy, cx + 1, cy, cx, cy + 1};
  (void)error;
  (void)n;
  s->add_polyline(s->context, h, 2, 0, kRed, 1.0);
  s->add_polyline(s->context, w, 2, 0, kRed, 1.0);
  s->add_points(s->context, dots, 3, kRed, 3.0);
  s->add_text(s->context, "test: cross drawn");
  return 0;
}
static const limbus_overlay kOverlays[] = {{"test.fail", "always fails", LIMBUS_OVERLAY, Fail},
                                           {"test.cross", "a cross at the fitted centre", LIMBUS_OVERLAY, Cross}};
static const limbus_plugin_descriptor kDescriptor = {LIMBUS_PLUGIN_ABI_VERSION, "test", "0", 2, kOverlays};
__attribute__((visibility("default"))) const limbus_plugin_descriptor* limbus_plugin_entry(void) {
  return &kDescriptor;
}
