// The series of corrections from many disk reports (jobs/report_series.h).
#include "limbus/jobs/report_series.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "limbus/common/errors.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/limits.h"

namespace limbus {
namespace {

void AddReport(const std::filesystem::path& path, SeriesInput* out) {
  const std::string p = path.string();
  DiskReportSummary s;
  try {
    s = ParseDiskReport(ReadTextFile(p, "disk report"), p);
  } catch (const InputError& e) {
    out->notes.push_back("left out " + p + ": " + e.what());
    return;
  }
  if (!s.image_utc) {
    out->notes.push_back("left out " + p + ": no image_utc (a report from before limbus wrote the image time)");
    return;
  }
  SeriesPoint pt;
  pt.report = p;
  pt.unix_s = s.image_utc->UnixSeconds();
  const double v[6] = {s.corrections.pitch_arcsec, s.corrections.roll_arcsec,   s.corrections.yaw_arcsec,
                       s.corrections.altitude_m,   s.corrections.scale_epsilon, s.limb_height_m};
  for (std::size_t k = 0; k < 6; ++k) pt.value[k] = v[k], pt.sigma[k] = s.sigma[k], pt.status[k] = s.status[k];
  out->points.push_back(pt);
}

}  // namespace

SeriesInput SeriesFromReports(const std::vector<std::string>& paths) {
  SeriesInput out;
  for (const std::string& given : paths) {
    const std::filesystem::path path(given);
    if (!std::filesystem::exists(path)) throw InputError(given + ": no such report or folder");
    if (!std::filesystem::is_directory(path)) {
      AddReport(path, &out);
      continue;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(path))
      if (e.is_regular_file() && e.path().extension() == ".json" && e.path().filename() != "summary.json")
        files.push_back(e.path());  // a limbus batch folder's summary is not a report
    std::sort(files.begin(), files.end());
    for (const auto& f : files) AddReport(f, &out);
  }
  if (out.points.empty())
    throw InputError(paths.front() + (paths.size() > 1 ? " ..." : "") + ": no disk report with an image time" +
                     (out.notes.empty() ? std::string() : " (" + out.notes.front() + ")"));
  std::stable_sort(out.points.begin(), out.points.end(),
                   [](const SeriesPoint& a, const SeriesPoint& b) { return a.unix_s < b.unix_s; });
  return out;
}

SeriesMean WeightedMean(const SeriesInput& series, std::size_t k) {
  SeriesMean m;
  double sw = 0.0, swv = 0.0;
  for (const SeriesPoint& p : series.points) {
    if (p.status[k] != "estimated" || !(p.sigma[k] > 0.0)) continue;
    const double w = 1.0 / (p.sigma[k] * p.sigma[k]);
    sw += w, swv += w * p.value[k], ++m.n;
  }
  if (m.n == 0) return m;
  m.mean = swv / sw;
  m.sigma = 1.0 / std::sqrt(sw);
  double ss = 0.0;
  for (const SeriesPoint& p : series.points)
    if (p.status[k] == "estimated" && p.sigma[k] > 0.0) ss += (p.value[k] - m.mean) * (p.value[k] - m.mean);
  m.spread = std::sqrt(ss / m.n);
  return m;
}

}  // namespace limbus
