// `limbus view`: look at a disk result, in a window or as a PNG.
#include <memory>

#include "cli/commands.h"
#include "viewer/viewer.h"

namespace limbus::app {

Command RegisterView(CLI::App& app) {
  struct Options {
    std::string report, screenshot, layout, size = "1024x1024";
  };
  auto o = std::make_shared<Options>();
  auto v = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand(
      "view", "Show a disk report over its image, or a target report in 3-D (window, or --screenshot PNG)");
  sub->add_option("report", o->report,
                  "A limbus disk report (with --points for the edge points), a targets solve report, or a target "
                  "observation file")
      ->required();
  sub->add_option("--screenshot", o->screenshot, "Render offscreen to this PNG instead of opening a window");
  sub->add_option("--size", o->size, "Window or screenshot size WxH (default 1024x1024)");
  AddLayoutOption(sub, &o->layout);
  AddOverlayOptions(sub, v.get());
  return {sub, [o, v] {
            v->screenshot = o->screenshot;
            ParseSize(o->size, v.get());
            const nlohmann::json document = ReadJsonFile(o->report, "report");
            const std::string format = ReportFormat(document, o->report);
            // The screenshot may overwrite neither the report nor the files it names.
            OutputFiles outputs({{"--screenshot", o->screenshot}, {"--layout", o->layout}},
                                format == "limbus-disk-report" ? DiskReportInputs(document, o->report)
                                                               : std::vector<NamedPath>{{"report", o->report}});
            if (!o->screenshot.empty()) v->write_to = outputs.Staging(o->screenshot).string();
            if (!o->layout.empty()) v->layout_to = outputs.Staging(o->layout).string();
            int status = 0;
            if (format == "limbus-target-report")
              status = ShowTargetScene(TargetSceneInputFromReport(ParseTargetReport(document.dump(), o->report)), *v);
            else if (format == "limbus-target-observations")  // a JSON of rays: solve it first
              status =
                  ShowTargetScene(TargetSceneInputFromReport(SolveTargetObservations(o->report, "all", std::cout)), *v);
            else
              status = ShowDiskScene(SceneInputFromReportJson(document, o->report), *v);
            if (status == 0) outputs.Commit();
            return status;
          }};
}

}  // namespace limbus::app
