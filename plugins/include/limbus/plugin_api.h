/* limbus/plugin_api.h -- the C interface of limbus viewer plugins.
 *
 * A plugin is a shared library that exports ONE function,
 *
 *     const limbus_plugin_descriptor* limbus_plugin_entry(void);
 *
 * returning a pointer to a descriptor with static storage. The app reads
 * `abi_version` (always the first member, in every ABI version) before it
 * touches anything else, and rejects the plugin unless it equals the app's
 * LIMBUS_PLUGIN_ABI_VERSION. Nothing may throw across this interface: the
 * callbacks are C functions that report failure by their return value and a
 * message. Coordinates are image pixels, (column, line), 0-based, pixel
 * centres at integers (core/include/limbus/conventions.h).
 *
 * Copy plugins/example/ to start a plugin; it builds against the installed
 * package with find_package(limbus) and the target limbus::plugin_api.
 */
#ifndef LIMBUS_PLUGIN_API_H
#define LIMBUS_PLUGIN_API_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Raised whenever a struct below changes layout or meaning. */
#define LIMBUS_PLUGIN_ABI_VERSION 1
#define LIMBUS_PLUGIN_ENTRY_SYMBOL "limbus_plugin_entry"

/* An ellipse in the image: centre, semi-axes and the tilt of the major axis
 * from the +column axis toward +line, radians. */
typedef struct limbus_ellipse {
  double centre_column, centre_line;
  double semi_major_px, semi_minor_px;
  double tilt_rad;
} limbus_ellipse;

/* One edge point as the disk pipeline left it. flag: "kept",
 * "segmentation", "radius16", "circle17" or "fourier18". */
typedef struct limbus_edge_point {
  double column, line;
  const char* flag;
  double residual_m; /* radial residual to the fitted ellipse in the auxiliary plane */
} limbus_edge_point;

/* What an overlay or analysis is given: read-only, valid during the call. */
typedef struct limbus_disk_view {
  int image_width_px, image_height_px;
  limbus_ellipse fitted, reference;
  size_t point_count;
  const limbus_edge_point* points;
} limbus_disk_view;

/* Where an overlay draws. `layer` is informative (the overlay's own name is
 * used for toggling); colours are RGB in [0, 1]; xy holds n (column, line)
 * pairs. The app copies everything before the call returns. */
typedef struct limbus_overlay_sink {
  void* context;
  void (*add_polyline)(void* context, const double* xy, size_t n, int closed, const double rgb[3], double width_px);
  void (*add_points)(void* context, const double* xy, size_t n, const double rgb[3], double size_px);
  void (*add_text)(void* context, const char* line); /* shown in the text panel and printed */
} limbus_overlay_sink;

typedef enum limbus_overlay_kind { LIMBUS_OVERLAY = 1, LIMBUS_ANALYSIS = 2 } limbus_overlay_kind;

typedef struct limbus_overlay {
  const char* name;        /* unique, e.g. "example.limb-ticks" */
  const char* description; /* one line */
  int kind;                /* limbus_overlay_kind */
  /* Returns 0 on success; otherwise writes a message into error (at most
   * error_size bytes, NUL-terminated) and returns non-zero. */
  int (*draw)(const limbus_disk_view* view, const limbus_overlay_sink* sink, char* error, size_t error_size);
} limbus_overlay;

typedef struct limbus_plugin_descriptor {
  int abi_version; /* LIMBUS_PLUGIN_ABI_VERSION when the plugin was built; first member, always */
  const char* name;
  const char* version;
  size_t overlay_count;
  const limbus_overlay* overlays;
} limbus_plugin_descriptor;

typedef const limbus_plugin_descriptor* (*limbus_plugin_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* LIMBUS_PLUGIN_API_H */
