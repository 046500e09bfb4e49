// `limbus view`: look at a disk result, in a window or as a PNG.
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "viewer/series.h"
#include "viewer/viewer.h"

namespace limbus::app {

Command RegisterView(CLI::App& app) {
  struct Options {
    std::vector<std::string> reports;
    std::string screenshot, layout, size = "1024x1024";
  };
  auto o = std::make_shared<Options>();
  auto v = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand(
      "view", "Show a disk report over its image, or a target report in 3-D (window, or --screenshot PNG)");
  sub->add_option("reports", o->reports,
                  "A limbus disk report (with --points for the edge points), a targets solve report, or a target "
                  "observation file; several disk reports or a folder of them: their corrections over time")
      ->required();
  sub->add_option("--screenshot", o->screenshot, "Render offscreen to this PNG instead of opening a window");
  sub->add_option("--size", o->size, "Window or screenshot size WxH (default 1024x1024)");
  AddLayoutOption(sub, &o->layout);
  AddOverlayOptions(sub, v.get());
  return {sub, [o, v] {
            v->screenshot = o->screenshot;
            ParseSize(o->size, v.get());
            if (o->reports.size() > 1 || std::filesystem::is_directory(o->reports.front())) {
              std::vector<NamedPath> inputs;
              for (const auto& r : o->reports) inputs.push_back({"report", r});
              OutputFiles outputs({{"--screenshot", o->screenshot}, {"--layout", o->layout}}, inputs);
              if (!o->screenshot.empty()) v->write_to = outputs.Staging(o->screenshot).string();
              if (!o->layout.empty()) v->layout_to = outputs.Staging(o->layout).string();
              const int status = ShowSeries(SeriesFromReports(o->reports), *v);
              if (status == 0) outputs.Commit();
              return status;
            }
            const std::string report = o->reports.front();
            const nlohmann::json document = ReadJsonFile(report, "report");
            const std::string format = ReportFormat(document, report);
            // The screenshot may overwrite neither the report nor the files it names.
            OutputFiles outputs({{"--screenshot", o->screenshot}, {"--layout", o->layout}},
                                format == "limbus-disk-report" ? DiskReportInputs(document, report)
                                                               : std::vector<NamedPath>{{"report", report}});
            if (!o->screenshot.empty()) v->write_to = outputs.Staging(o->screenshot).string();
            if (!o->layout.empty()) v->layout_to = outputs.Staging(o->layout).string();
            int status = 0;
            if (format == "limbus-target-report")
              status = ShowTargetScene(TargetSceneInputFromReport(ParseTargetReport(document.dump(), report)), *v);
            else if (format == "limbus-target-observations")  // a JSON of rays: solve it first
              status =
                  ShowTargetScene(TargetSceneInputFromReport(SolveTargetObservations(report, "all", std::cout)), *v);
            else
              status = ShowDiskScene(SceneInputFromReportJson(document, report), *v);
            if (status == 0) outputs.Commit();
            return status;
          }};
}

}  // namespace limbus::app
