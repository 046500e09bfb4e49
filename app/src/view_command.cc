// `limbus view`: look at a disk result, in a window or as a PNG.
#include <memory>

#include "commands.h"
#include "viewer.h"

namespace limbus::app {

Command RegisterView(CLI::App& app) {
  struct Options {
    std::string report, screenshot, size = "1024x1024";
  };
  auto o = std::make_shared<Options>();
  auto v = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand("view", "Show a disk report over its image, or a target report in 3-D (window, or --screenshot PNG)");
  sub->add_option("report", o->report, "Report JSON written by limbus disk (with --points for the edge points) or limbus targets solve")->required();
  sub->add_option("--screenshot", o->screenshot, "Render offscreen to this PNG instead of opening a window");
  sub->add_option("--size", o->size, "Window or screenshot size WxH (default 1024x1024)");
  AddOverlayOptions(sub, v.get());
  return {sub, [o, v] {
            v->screenshot = o->screenshot;
            ParseSize(o->size, v.get());
            if (ReportFormat(o->report) == "limbus-target-report")
              return ShowTargetScene(TargetSceneInputFromReportFile(o->report), *v);
            return ShowDiskScene(SceneInputFromReportFile(o->report), *v);
          }};
}

}  // namespace limbus::app
