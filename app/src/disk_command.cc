// `limbus disk`: the disk pipeline on one image, with a JSON report.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.h"
#include "limbus/conventions.h"
#include "limbus/disk_pipeline.h"
#include "viewer.h"

namespace limbus::app {
namespace {

struct DiskOptions {
  std::string image, meta, report, points, screenshot, size = "1024x1024", fit = "geometric", edge_mode = "area", local_level = "visible";
  double limb_height_m = 0.0;
  int polynomial_degree = 1;
};

int RunDisk(const DiskOptions& o) {
  DiskPipelineOptions po;
  const auto method = FitMethodFromString(o.fit);
  if (!method) throw UsageError("--fit: expected one of paper, known-ratio, halir-flusser, geometric; got \"" + o.fit + "\"");
  po.fit_method = *method;
  if (o.edge_mode == "paper") {
    po.edge_mode = EdgeMode::kPaper;
  } else if (o.edge_mode == "marching-squares") {
    po.edge_mode = EdgeMode::kMarchingSquares;
  } else if (o.edge_mode == "area") {
    po.edge_mode = EdgeMode::kArea;
  } else {
    throw UsageError("--edge-mode: expected area, marching-squares or paper; got \"" + o.edge_mode + "\"");
  }
  if (o.local_level == "always") {
    po.local_level = LocalLevel::kAlways;
  } else if (o.local_level == "never") {
    po.local_level = LocalLevel::kNever;
  } else if (o.local_level == "visible") {
    po.local_level = LocalLevel::kVisibleOnly;
  } else {
    throw UsageError("--local-level: expected visible, always or never; got \"" + o.local_level + "\"");
  }
  if (!(o.limb_height_m >= 0.0 && o.limb_height_m <= 200e3)) throw UsageError("--limb-height-m: expected a number in [0, 200000]");
  if (o.polynomial_degree < 1 || o.polynomial_degree > 5) throw UsageError("--degree: expected 1 to 5");
  po.limb_height_m = o.limb_height_m;
  po.polynomial_degree = o.polynomial_degree;

  const ImageMetadata meta = LoadImageMetadata(o.meta);
  const cv::Mat image = ReadGreyImage(o.image);
  DiskReport report;
  try {
    report = RunDiskPipeline(image, meta, po);
  } catch (const DiskPipelineError& e) {
    std::cerr << "limbus disk: cannot geo-reference " << o.image << ": " << e.what() << "\n";
    return 3;
  }
  std::ofstream out(o.report, std::ios::binary);
  if (!out) throw InputError(o.report + ": cannot write the report");
  out << DiskReportToJson(report, meta, po, o.image, o.points);
  if (!out) throw InputError(o.report + ": writing the report failed");
  if (!o.points.empty()) WritePointsCsv(report, o.points);

  const auto& c = report.corrections;
  std::cout << std::fixed << std::setprecision(2) << "points: " << report.points.size() << " found, "
            << report.counts[PointFlag::kKept] << " kept; fit " << ToString(report.fit.method) << ", rms "
            << report.fit.rms_residual << " m\n"
            << "corrections: pitch " << c.pitch_arcsec << " arcsec, roll " << c.roll_arcsec << " arcsec, yaw "
            << c.yaw_arcsec << " arcsec" << (report.fit.tilt_fixed ? " (tilt fixed)" : "") << ", altitude " << c.altitude_m
            << " m, scale epsilon " << std::setprecision(6) << c.scale_epsilon << "\n";
  double total = 0;
  for (const auto& [stage, ms] : report.stage_ms) total += ms;
  std::cout << std::setprecision(1) << "time " << total << " ms; wrote " << o.report << (o.points.empty() ? "" : ", " + o.points) << "\n";
  if (!o.screenshot.empty()) {
    ViewOptions v;
    v.screenshot = o.screenshot;
    ParseSize(o.size, &v);
    return ShowDiskScene(SceneInputFromReport(report, image, o.image), v);
  }
  return 0;
}

}  // namespace

Command RegisterDisk(CLI::App& app) {
  auto o = std::make_shared<DiskOptions>();
  CLI::App* sub = app.add_subcommand("disk", "Geo-reference a full-disk image from its limb");
  sub->add_option("image", o->image, "Image (8- or 16-bit PNG or TIFF)")->required();
  sub->add_option("--meta", o->meta, "Nominal image metadata JSON")->required();
  sub->add_option("--report", o->report, "Output report JSON")->required();
  sub->add_option("--points", o->points, "Output CSV of every edge point with its flag and residual");
  sub->add_option("--fit", o->fit, "Ellipse fit: paper, known-ratio, halir-flusser, geometric (default)");
  sub->add_option("--edge-mode", o->edge_mode, "Edge points: area (default), marching-squares or paper");
  sub->add_option("--local-level", o->local_level,
                  "Edge level per point from the pixels either side: visible (default: visible bands only), always, never");
  sub->add_option("--limb-height-m", o->limb_height_m, "Apparent limb height of the atmosphere to compensate, m");
  sub->add_option("--screenshot", o->screenshot, "Also render the QA view offscreen to this PNG");
  sub->add_option("--size", o->size, "Screenshot size WxH (default 1024x1024)");
  sub->add_option("--degree", o->polynomial_degree, "Degree of the geo-referencing polynomial (default 1)");
  return {sub, [o] { return RunDisk(*o); }};
}

}  // namespace limbus::app
