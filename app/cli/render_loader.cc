// The program's views: each loads the render module (viewer/render_module.h)
// on first use and calls its own. The viewer library has the real functions;
// the program links this file instead, and so none of VTK.
#include <mutex>

#include "limbus/common/modules.h"
#include "viewer/plugins.h"
#include "viewer/render_module.h"

namespace limbus::app {
namespace {

const RenderModuleV1& Views() {
  // A failed load is retried on the next call (and fails the same way).
  static std::mutex mutex;
  static const RenderModuleV1* views = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (views == nullptr)
    views = static_cast<const RenderModuleV1*>(
        LoadModuleTable(LimbusLibraryFolder() / kRenderModuleFile, kRenderModuleEntry, "views",
                        "it is built and installed with the program; QA screenshots and windows need it"));
  return *views;
}

}  // namespace

int ShowDiskScene(const DiskSceneInput& input, const ViewOptions& options) { return Views().show_disk(input, options); }
int ShowTargetScene(const TargetSceneInput& input, const ViewOptions& options) {
  return Views().show_target(input, options);
}
int ShowSeries(const SeriesInput& series, const ViewOptions& options) { return Views().show_series(series, options); }

}  // namespace limbus::app
