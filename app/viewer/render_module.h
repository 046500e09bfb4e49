// The views that draw with VTK, in a module of their own (liblimbus_render.so,
// in <bindir>/../<libdir>/limbus, the same place in the build tree) that the
// program loads on its first view.
//
// Debian's VTK brings about half of the program's shared libraries; loaded
// with every `limbus` run they were most of its start-up (the dynamic
// loader's symbol lookups and the kernel's page faults), paid by every
// `limbus disk` or `limbus batch` that draws nothing. The program
// itself has the views' inputs and options (viewer/viewer.h, no VTK); only a
// run that draws (a QA screenshot, a window) loads this.
#pragma once

#include "viewer/series.h"
#include "viewer/viewer.h"

namespace limbus::app {

// What the module (render_module.cc) hands out. Each function is the viewer
// library's own (viewer/viewer.h, viewer/series.h) and throws as it does.
struct RenderModuleV1 {
  const char* limbus_version;  // LIMBUS_VERSION_STRING of the build that made the module
  int (*show_disk)(const DiskSceneInput& input, const ViewOptions& options);
  int (*show_target)(const TargetSceneInput& input, const ViewOptions& options);
  int (*show_series)(const SeriesInput& series, const ViewOptions& options);
};

// The module's one symbol, a function returning its table.
inline constexpr const char* kRenderModuleEntry = "limbus_render_module_v1";
inline constexpr const char* kRenderModuleFile = "liblimbus_render.so";

}  // namespace limbus::app
