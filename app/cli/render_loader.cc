// The program's views: each loads the render module (viewer/render_module.h)
// on first use and calls its own. The viewer library has the real functions;
// the program links this file instead, and so none of VTK.
#include "limbus/common/modules.h"
#include "viewer/plugins.h"
#include "viewer/render_module.h"

namespace limbus::app {
namespace {

const RenderModuleV1& Views() {
  return ModuleTable<RenderModuleV1>([] { return LimbusLibraryFolder() / kRenderModuleFile; }, kRenderModuleEntry,
                                     "views",
                                     "it is built and installed with the program; QA screenshots and windows need it");
}

}  // namespace

int ShowDiskScene(const DiskSceneInput& input, const ViewOptions& options) { return Views().show_disk(input, options); }
int ShowTargetScene(const TargetSceneInput& input, const ViewOptions& options) {
  return Views().show_target(input, options);
}
int ShowSeries(const SeriesInput& series, const ViewOptions& options) { return Views().show_series(series, options); }

}  // namespace limbus::app
