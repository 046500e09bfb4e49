// liblimbus_render.so: the viewer library's views behind one entry point
// (viewer/render_module.h).
#include "viewer/render_module.h"

#include "limbus_config.h"

namespace limbus::app {
namespace {

constexpr RenderModuleV1 kViews{LIMBUS_VERSION_STRING, &ShowDiskScene, &ShowTargetScene, &ShowSeries};

}  // namespace
}  // namespace limbus::app

// const void*, the type every module entry has (limbus/common/modules.h).
extern "C" __attribute__((visibility("default"))) const void* limbus_render_module_v1() { return &limbus::app::kViews; }
