// The batch use case (jobs/batch.h).
#include "limbus/jobs/batch.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "limbus/common/errors.h"
#include "limbus/disk/correction_estimate.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/image_input.h"
#include "limbus/io/limits.h"
#include "limbus/io/output_files.h"
#include "limbus/jobs/report_series.h"

namespace limbus {
namespace {

namespace fs = std::filesystem;

bool IsSidecarOrAncillary(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.size() > 10 && name.substr(name.size() - 10) == ".meta.json";
}

// HRIT segments of one image share their name but for the segment field:
// JMA "IMG_DK01B11_202009201110_010" (the last "_NNN"), EUMETSAT
// "H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__" (the
// sixth field). Prologues and epilogues are found by the reader beside them.
std::string ImageKey(const fs::path& p, ImageFormat format) {
  std::string name = p.filename().string();
  if (format == ImageFormat::kHimawariHsd) {  // HS_H08_20200920_1110_B11_FLDK_R20_S0110.DAT: the last field
    const auto u = name.rfind("_S");
    return u == std::string::npos ? name : name.substr(0, u);
  }
  if (format != ImageFormat::kHrit) return name;
  if (name.size() > 4 && name.substr(name.size() - 4) == ".bz2") name.erase(name.size() - 4);
  if (name.rfind("IMG_", 0) == 0) {
    const auto u = name.rfind('_');
    return u == std::string::npos ? name : name.substr(0, u);
  }
  std::vector<std::string> fields;
  std::stringstream in(name);
  for (std::string f; std::getline(in, f, '-');) fields.push_back(f);
  if (fields.size() >= 7) fields[5] = "*";
  std::string key;
  for (const auto& f : fields) key += (key.empty() ? "" : "-") + f;
  return key;
}

bool IsProEpi(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.find("-PRO______-") != std::string::npos || name.find("-EPI______-") != std::string::npos;
}

// A file-name-safe id. A key whose characters had to be replaced (other
// than the '*' of an HRIT set's segment field) carries a hash of the key as
// given, so that "a b.png" and "a_b.png", or "ä.png" and "ö.png", stay two
// ids. A long one keeps its first 180 characters and the hash: its outputs'
// names (with ".report.json", or a staging name's ".limbus-PID-N") must stay
// under NAME_MAX, 255 bytes.
std::string SafeId(std::string key) {
  constexpr std::size_t kMaxId = 200, kKept = 180;
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a of the key as given
  for (unsigned char c : key) hash = (hash ^ c) * 1099511628211ull;
  bool replaced = false;
  for (char& c : key)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
      replaced = replaced || c != '*', c = '_';
  char suffix[20];
  std::snprintf(suffix, sizeof suffix, "-%016llx", static_cast<unsigned long long>(hash));
  if (key.size() > kMaxId) return key.substr(0, kKept) + suffix;
  return replaced ? key + std::string(suffix).substr(0, 9) : key;
}

// An HRIT segment's channel from its name: EUMETSAT's fifth field
// ("IR_108___" -> "IR_108"), JMA's band ("IMG_DK01B11_..." -> "B11").
std::string HritChannelOfName(const fs::path& p) {
  const std::string name = p.filename().string();
  std::vector<std::string> fields;
  std::stringstream in(name);
  const char sep = name.rfind("IMG_", 0) == 0 ? '_' : '-';
  for (std::string f; std::getline(in, f, sep);) fields.push_back(f);
  if (sep == '_') return fields.size() >= 2 && fields[1].size() > 4 ? fields[1].substr(4) : "";
  if (fields.size() < 8) return "";
  std::string c = fields[4];
  c.erase(c.find_last_not_of('_') + 1);
  return c;
}

// A manifest's lines (one image each: its files; '#' starts a comment), as
// images keyed by the first file's name; another line's image of the same
// name (x.png of two folders) keeps its own key. A file that is not an image
// limbus reads, or an image already on another line, is an InputError naming
// the line: nothing on a line vanishes, nothing is run twice.
void AddManifest(const std::string& given, const std::function<void(const fs::path&, const std::string&)>& add_file) {
  const fs::path p(given);
  std::string text = ReadTextFile(given, "manifest");
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte order mark (editors on Windows)
  std::istringstream lines(text);
  std::map<std::string, std::string> line_keys;  // an image's key -> its line
  std::map<fs::path, int> first_files;           // a line's first file -> its line number
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::vector<std::string> files;  // names with spaces in double quotes: "day 1/a.png"
    for (std::string w; words >> std::quoted(w);) files.push_back(w);
    if (files.empty()) continue;
    const std::string where = given + ": line " + std::to_string(n) + ": ";
    const auto path_of = [&](const std::string& f) {
      return fs::path(f).is_absolute() ? fs::path(f) : p.parent_path() / f;
    };
    for (const auto& f : files) {
      const fs::path fp = path_of(f);
      if (!fs::exists(fp)) throw InputError(where + "no such file " + f);
      if (fs::is_directory(fp)) throw InputError(where + f + " is a folder: give a folder as an input of its own");
      if (!IsSidecarOrAncillary(fp) && !IsProEpi(fp) && DetectImageFormat(fp) == ImageFormat::kUnknown)
        throw InputError(where + f + " is not an image file limbus reads (a manifest lists image files only)");
    }
    const fs::path first = path_of(files.front());
    std::error_code ec;
    const fs::path same = fs::weakly_canonical(first, ec);
    if (const auto [at, fresh] = first_files.emplace(ec ? first : same, n); !fresh)
      throw InputError(where + files.front() + " is already the image of line " + std::to_string(at->second));
    std::string key = ImageKey(first, DetectImageFormat(first));
    const std::string line_of = given + ":" + std::to_string(n);
    if (const auto [at, fresh] = line_keys.emplace(key, line_of); !fresh && at->second != line_of)
      key += "~" + std::to_string(n);
    for (const auto& f : files) add_file(path_of(f), key);
  }
}

}  // namespace

std::vector<BatchImage> CollectBatchImages(const std::vector<std::string>& inputs, const std::string& channel) {
  std::map<std::string, BatchImage> by_key;
  auto add_file = [&](const fs::path& p, const std::string& line_key) {
    if (IsSidecarOrAncillary(p) || IsProEpi(p)) return;
    const ImageFormat f = DetectImageFormat(p);
    if (f == ImageFormat::kUnknown) return;
    if (!channel.empty() && f == ImageFormat::kHrit && HritChannelOfName(p) != channel) return;
    if (!channel.empty() && f == ImageFormat::kHimawariHsd &&
        p.filename().string().find("_" + channel + "_") == std::string::npos)
      return;  // HS_H08_..._B11_FLDK_...: the band field
    const std::string key = line_key.empty() ? ImageKey(p, f) : line_key;
    BatchImage& im = by_key[key];
    im.id = SafeId(key);
    if (std::find(im.files.begin(), im.files.end(), p) != im.files.end()) return;  // given twice
    // Two files of one name from two folders (another day's x.png, the same segment twice) are not one image.
    for (const fs::path& other : im.files)
      if (line_key.empty() &&
          ((f != ImageFormat::kHrit && f != ImageFormat::kHimawariHsd) || other.filename() == p.filename()))
        throw InputError(other.string() + " and " + p.string() + " would be one image under the id " + im.id +
                         " (their file name): give each folder its own run and --out, or list them in a manifest");
    im.files.push_back(p);
    if (f == ImageFormat::kSeviriNative) im.channel = channel;  // the one of its channels to read
    if (f == ImageFormat::kPngOrTiff) im.meta = p.parent_path() / (p.stem().string() + ".meta.json");
  };
  for (const std::string& given : inputs) {
    const fs::path p(given);
    if (!fs::exists(p)) throw InputError(given + ": no such file or folder");
    if (fs::is_directory(p)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) add_file(f, "");
    } else if (DetectImageFormat(p) != ImageFormat::kUnknown) {
      add_file(p, "");
    } else {
      AddManifest(given, add_file);
    }
  }
  std::vector<BatchImage> images;
  for (auto& [key, im] : by_key) {
    std::sort(im.files.begin(), im.files.end());
    images.push_back(std::move(im));
  }
  std::sort(images.begin(), images.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return images;
}

namespace {

// A report already in DIR that parses, of this image's files, is done. One
// of other files under the same id (another folder's x.png) is an
// InputError: running would replace it, skipping would show its results.
bool Done(const fs::path& report, const BatchImage& im) {
  std::error_code ec;
  if (!fs::exists(report, ec)) return false;
  DiskReportSummary s;
  try {
    s = ParseDiskReport(ReadTextFile(report.string(), "report"), report.string());
  } catch (const InputError&) {
    return false;
  }
  const auto canonical = [](const fs::path& p) {
    std::error_code e;
    const fs::path c = fs::weakly_canonical(p, e);
    return e ? p.lexically_normal() : c;
  };
  std::set<fs::path> mine, theirs;
  for (const fs::path& f : im.files) mine.insert(canonical(f));
  for (const std::string& f : s.image_files)  // the prologue and epilogue the reader found beside are extra
    if (!IsProEpi(f)) theirs.insert(canonical(f));
  if (mine == theirs) return true;
  std::string listed;
  for (const std::string& f : s.image_files) listed += (listed.empty() ? "" : ", ") + f;
  throw InputError(report.string() + " is the report of " + listed + ", not of " + im.files.front().string() +
                   (im.files.size() > 1 ? " (and its other files)" : "") +
                   ": another image under the same id; give another --out, or remove that report to redo it");
}

// VTK renders one window at a time per process: screenshots are taken one by
// one whatever the threads.
std::mutex& ScreenshotLock() {
  static std::mutex lock;
  return lock;
}

// `buffers`: the worker thread's, reused from image to image.
BatchOutcome ProcessImage(const BatchImage& im, const BatchJob& batch, ReadBuffers* buffers) {
  const fs::path& out_dir = batch.out;
  const BatchOutputs& extra = batch.outputs;
  const auto start = std::chrono::steady_clock::now();
  BatchOutcome o{im.id, "ok", "", 0.0, ""};
  const fs::path report = out_dir / (im.id + ".report.json");
  const fs::path failed = out_dir / (im.id + ".failed.txt");
  const fs::path points = out_dir / (im.id + ".points.csv"), qa = out_dir / (im.id + ".qa.png");
  try {
    std::vector<NamedPath> inputs;
    for (const auto& f : im.files) inputs.push_back({"image", f});
    std::vector<NamedPath> outs{{"report", report}};
    if (extra.points) outs.push_back({"points", points});
    if (extra.screenshots) outs.push_back({"screenshot", qa});
    OutputFiles outputs(outs, inputs);
    // The sidecar: set for a PNG/TIFF only (it has no navigation of its own; such files are read whole).
    DiskJob job;
    job.files = im.files;
    job.metadata = im.meta;
    job.pipeline = batch.pipeline;
    job.read.buffers = buffers;
    job.read.channel = im.channel;
    job.measure = extra.measure;
    job.band_only = !extra.screenshots;
    const DiskRun run = RunDiskJob(job);
    const LandmarkReport* marks = run.landmarks ? &*run.landmarks : nullptr;
    if (!run.failure.empty()) throw DiskPipelineError(run.failure);
    const DiskPipelineOptions& po = run.options;
    const ImageInput& input = run.input;
    const ImageMetadata& meta = run.meta;
    const DiskReport& r = run.report;
    const std::string points_name = extra.points ? points.filename().string() : "";
    outputs.WriteText(report, DiskReportToJson(r, meta, po, input.files.front(), points_name, &input, marks), "report");
    if (extra.points) outputs.WriteText(points, PointsCsv(r), "points file");
    if (extra.screenshots) {
      if (!batch.screenshot) throw InputError("limbus batch: screenshots asked for, but no renderer given");
      std::lock_guard<std::mutex> g(ScreenshotLock());
      batch.screenshot(run, qa, outputs.Staging(qa));
    }
    outputs.Commit();
    if (!r.quality.ok) o.status = "implausible", o.reason = r.quality.errors.front();
    std::error_code ec;
    fs::remove(failed, ec);            // an old failure note of this image; a report now stands
  } catch (const std::exception& e) {  // InputError, DiskPipelineError: recorded, the run goes on
    o.status = "failed";
    o.reason = e.what();
    try {
      OutputFiles outputs({{"failure note", failed}}, {});
      outputs.WriteText(failed, o.reason + "\n", "failure note");
      outputs.Commit();
    } catch (const std::exception& note) {  // the run ends with exit 2 naming it, after the others
      o.note_lost = note.what();
    }
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

// A text cell, quoted where it holds a comma, a quote or a line break, and
// with a leading ' where it starts as a spreadsheet formula does (= + - @):
// an input named "=2+3" must not be evaluated when the summary is opened.
std::string CsvField(std::string s) {
  if (!s.empty() && (s[0] == '=' || s[0] == '+' || s[0] == '-' || s[0] == '@')) s.insert(0, "'");
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

// summary.csv and summary.json from every report and failure note in the folders.
// The report's stage times (its "time_ms" block), null when it has none.
nlohmann::ordered_json StageTimes(const std::string& report) {
  const auto j = nlohmann::ordered_json::parse(ReadTextFile(report, "report"), nullptr, false);
  return !j.is_discarded() && j.is_object() && j.contains("time_ms") ? j["time_ms"] : nlohmann::ordered_json();
}

// Each (platform, channel) group's inverse-variance means: never pooled
// across satellites or channels, and none (null) of no estimate.
nlohmann::ordered_json GroupMeans(const std::map<std::pair<std::string, std::string>, SeriesInput>& groups) {
  nlohmann::ordered_json group_means = nlohmann::ordered_json::array();
  for (const auto& [key, group] : groups) {
    nlohmann::ordered_json means;
    for (std::size_t k = 0; k < 5; ++k) {
      const SeriesMean m = WeightedMean(group, k);
      // No mean of no estimate: null, never "0 +- 0".
      means[kCorrectionNames[k]] =
          m.n == 0
              ? nlohmann::ordered_json()
              : nlohmann::ordered_json{{"weighted_mean", m.mean}, {"sigma", m.sigma}, {"spread", m.spread}, {"n", m.n}};
    }
    group_means.push_back(
        {{"platform", key.first}, {"channel", key.second}, {"reports", group.points.size()}, {"means", means}});
  }
  return group_means;
}

// summary.csv's header; returns its number of columns.
int WriteSummaryCsvHeader(std::ostream& csv) {
  csv << std::setprecision(10)
      << "id,status,reason,platform,channel,instrument,slot_utc,image_utc,quality,source_format,edge,coverage_deg,"
         "points_kept";
  int columns = 13;
  for (const char* n : kCorrectionNames) csv << "," << n << ",sigma_" << n << ",status_" << n, columns += 3;
  for (const char* axis : {"east", "north"})  // the report's inr block: the Earth's shift, east and north positive
    csv << ",inr_" << axis << "_px,sigma_inr_" << axis << "_px,inr_" << axis << "_km,inr_" << axis << "_urad",
        columns += 4;
  csv << "\n";
  return columns;
}

// The folders' reports (by file name) and failure notes (id, text), sorted.
void ListResults(const std::vector<fs::path>& dirs, std::vector<std::string>* reports,
                 std::vector<std::pair<std::string, std::string>>* failures) {
  for (const auto& d : dirs)
    for (const auto& e : fs::directory_iterator(d)) {
      std::error_code ec;
      if (!e.is_regular_file(ec)) continue;  // a folder or a FIFO under a report's name is no result
      const std::string name = e.path().filename().string();
      if (name.size() > 12 && name.substr(name.size() - 12) == ".report.json") reports->push_back(e.path().string());
      if (name.size() > 11 && name.substr(name.size() - 11) == ".failed.txt")
        failures->emplace_back(name.substr(0, name.size() - 11), ReadTextFile(e.path().string(), "failure note"));
    }
  std::sort(reports->begin(), reports->end(),
            [](const auto& a, const auto& b) { return fs::path(a).filename() < fs::path(b).filename(); });
  std::sort(failures->begin(), failures->end());
}

}  // namespace

std::size_t WriteBatchSummary(const std::vector<fs::path>& dirs, const fs::path& out_dir,
                              const std::optional<ShardRecord>& shard, std::vector<std::string>* notes) {
  fs::create_directories(out_dir);
  std::vector<std::string> reports;
  std::vector<std::pair<std::string, std::string>> failures;
  ListResults(dirs, &reports, &failures);
  std::ostringstream csv;
  // Every row the same columns; a failed image's are empty after its reason.
  const int columns = WriteSummaryCsvHeader(csv);
  nlohmann::ordered_json images = nlohmann::ordered_json::array();
  SeriesInput series;
  try {
    if (!reports.empty()) series = SeriesFromReports(reports);
  } catch (const InputError& e) {  // none of them usable: each is left out, the run's summary still written
    series.notes.push_back(e.what());
  }
  if (notes) *notes = series.notes;
  // The run's images by (platform, channel): means are never pooled across satellites or channels.
  std::map<std::pair<std::string, std::string>, SeriesInput> groups;
  for (const SeriesPoint& p : series.points) {
    const std::string id = fs::path(p.report).filename().string();
    const std::string short_id = id.substr(0, id.size() - 12);
    const DiskReportSummary s = ParseDiskReport(ReadTextFile(p.report, "report"), p.report);
    groups[{s.source_platform, s.source_channel}].points.push_back(p);
    const std::string utc = UtcTime::FromUnixSeconds(p.unix_s).ToIso8601();
    csv << CsvField(short_id) << ",ok,," << CsvField(s.source_platform) << "," << CsvField(s.source_channel) << ","
        << CsvField(s.source_instrument) << "," << s.source_slot_utc << "," << utc << ","
        << (s.quality_ok ? "ok" : "implausible") << "," << CsvField(s.source_format) << "," << s.edge << ","
        << s.coverage_deg << "," << s.points_kept;
    nlohmann::ordered_json j = {{"id", short_id},
                                {"status", "ok"},
                                {"platform", s.source_platform},
                                {"channel", s.source_channel},
                                {"instrument", s.source_instrument},
                                {"slot_utc", s.source_slot_utc},
                                {"image_utc", utc},
                                {"quality_ok", s.quality_ok},
                                {"source_format", s.source_format},
                                {"edge", s.edge},
                                {"coverage_deg", s.coverage_deg},
                                {"points_kept", s.points_kept}};
    for (std::size_t k = 0; k < 6; ++k) {
      csv << "," << p.value[k] << "," << p.sigma[k] << "," << p.status[k];
      j[kCorrectionNames[k]] = {{"value", p.value[k]}, {"sigma", p.sigma[k]}, {"status", p.status[k]}};
    }
    for (const auto* v : {&s.inr_east, &s.inr_north})
      for (double x : *v) {
        csv << ",";
        if (std::isfinite(x)) csv << x;
      }
    csv << "\n";
    j["quality_errors"] = s.quality_errors;
    j["quality_warnings"] = s.quality_warnings;
    j["timing_ms"] = StageTimes(p.report);  // in summary.json only: a rerun's times differ, its numbers do not
    images.push_back(j);
  }
  for (const auto& [id, reason] : failures) {
    csv << CsvField(id) << ",failed," << CsvField(reason.substr(0, reason.find('\n'))) << std::string(columns - 3, ',')
        << "\n";
    images.push_back({{"id", id}, {"status", "failed"}, {"reason", reason.substr(0, reason.find('\n'))}});
  }
  const nlohmann::ordered_json group_means = GroupMeans(groups);
  nlohmann::ordered_json summary = {
      {"format", "limbus-batch-summary"}, {"version", 2},         {"images", images}, {"reports", series.points.size()},
      {"failed", failures.size()},        {"groups", group_means}};
  if (shard) summary["shard"] = {{"k", shard->k}, {"n", shard->n}, {"images", shard->images}};
  summary["notes"] = series.notes;  // reports left out of the summary, and why
  OutputFiles outputs({{"summary.csv", out_dir / "summary.csv"}, {"summary.json", out_dir / "summary.json"}}, {});
  outputs.WriteText(out_dir / "summary.csv", csv.str(), "summary");
  outputs.WriteText(out_dir / "summary.json", summary.dump(2) + "\n", "summary");
  outputs.Commit();
  return failures.size();
}

void CheckBatchShards(const std::vector<fs::path>& dirs, const fs::path& out) {
  std::map<int, fs::path> seen;
  std::map<fs::path, fs::path> folders;  // each folder once: a folder given twice would count its images twice
  std::error_code out_ec;
  const fs::path out_same = out.empty() ? out : fs::weakly_canonical(out, out_ec);
  int n = 0;
  bool any_plain = false;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (!fs::exists(d, ec)) throw InputError(d.string() + ": no such folder to merge");
    const fs::path same = fs::weakly_canonical(d, ec);
    if (const auto [at, fresh] = folders.emplace(ec ? d : same, d); !fresh)
      throw InputError(d.string() + ": given twice to --merge (also as " + at->second.string() + ")");
    if (!out.empty() && !out_ec && !ec && same == out_same)
      throw InputError("--out " + out.string() + " is one of the folders merged (" + d.string() +
                       "): its summary would be replaced; give another --out");
    if (!fs::is_directory(d, ec)) throw InputError(d.string() + ": a file, not the output folder of a batch run");
    const fs::path summary = d / "summary.json";
    if (!fs::exists(summary)) {
      throw InputError(d.string() +
                       ": no summary.json: the run into this folder did not finish (run it again, it "
                       "resumes)");
    }
    const auto j = nlohmann::json::parse(ReadTextFile(summary.string(), "summary"), nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw InputError(summary.string() + ": not a limbus batch summary");
    if (!j.contains("shard")) {
      any_plain = true;
      continue;
    }
    // Whole numbers where the run wrote them; a hand-edited file is named, not thrown past.
    auto count = [&](const nlohmann::json& parent, const char* key, const std::string& field) {
      if (!parent.is_object() || !parent.contains(key) || !parent[key].is_number_unsigned())
        throw InputError(summary.string() + ": field '" + field + "': expected a whole number >= 0");
      return parent[key].get<std::size_t>();
    };
    const auto& sh = j["shard"];
    const auto k = static_cast<int>(std::min<std::size_t>(count(sh, "k", "shard.k"), 1u << 20));
    const auto dn = static_cast<int>(std::min<std::size_t>(count(sh, "n", "shard.n"), 1u << 20));
    const std::size_t want = count(sh, "images", "shard.images");
    const std::size_t have = count(j, "reports", "reports") + count(j, "failed", "failed");
    if (n != 0 && dn != n)
      throw InputError(summary.string() + ": field 'shard.n': " + std::to_string(dn) + " shares where " +
                       seen.begin()->second.string() + " has " + std::to_string(n));
    n = dn;
    if (seen.count(k))
      throw InputError(d.string() + ": shard " + std::to_string(k) + "/" + std::to_string(n) + " is also in " +
                       seen[k].string());
    seen[k] = d;
    if (have < want)
      throw InputError(d.string() + ": shard " + std::to_string(k) + "/" + std::to_string(n) + " has " +
                       std::to_string(have) + " of its " + std::to_string(want) + " images (run it again)");
  }
  if (n == 0) return;
  if (any_plain) throw InputError("--merge: some folders are shards of a run and some are not");
  for (int k = 1; k <= n; ++k)
    if (!seen.count(k))
      throw InputError("--merge: shard " + std::to_string(k) + "/" + std::to_string(n) + " is missing");
}

ShardRecord ParseShard(const std::string& text) {
  // Digits only, no sign, space or leading zero: "01/03" and " 1/3" would name a share another run's "1/3" does not.
  const auto number = [](const std::string& t, int* v) {
    if (t.empty() || t.size() > 6 || t[0] == '0' || !std::all_of(t.begin(), t.end(), ::isdigit)) return false;
    *v = std::stoi(t);
    return true;
  };
  const auto slash = text.find('/');
  int k = 0, n = 0;
  if (slash == std::string::npos || !number(text.substr(0, slash), &k) || !number(text.substr(slash + 1), &n) || k > n)
    throw InputError("--shard: expected K/N with 1 <= K <= N, got \"" + text + "\"");
  return {k, n, 0};
}

std::vector<BatchImage> ShareOf(const std::vector<BatchImage>& images, ShardRecord* shard) {
  std::vector<BatchImage> mine;
  for (std::size_t i = 0; i < images.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(shard->n)) == shard->k - 1) mine.push_back(images[i]);
  shard->images = mine.size();
  return mine;
}

namespace {

// Which images are done, before any runs: a parsable report of this image
// and the extra outputs asked for this time. A report of another image under
// one's id stops the run (InputError, exit 2).
std::vector<char> DoneImages(const std::vector<BatchImage>& images, const BatchJob& o) {
  std::vector<char> done(images.size(), 0);
  for (std::size_t i = 0; i < images.size(); ++i)
    done[i] = Done(o.out / (images[i].id + ".report.json"), images[i]) &&
              (!o.outputs.points || fs::exists(o.out / (images[i].id + ".points.csv"))) &&
              (!o.outputs.screenshots || fs::exists(o.out / (images[i].id + ".qa.png")));
  return done;
}

}  // namespace

std::vector<BatchOutcome> RunBatch(const BatchJob& job) {
  fs::create_directories(job.out);
  const std::vector<BatchImage>& images = job.images;
  const std::vector<char> done = DoneImages(images, job);
  std::atomic<std::size_t> next{0};
  std::mutex lock;
  std::vector<BatchOutcome> outcomes;
  auto worker = [&] {
    ReadBuffers buffers;
    for (std::size_t i; (i = next++) < images.size();) {
      const BatchOutcome r = done[i] ? BatchOutcome{images[i].id, "skipped", "report present", 0.0, ""}
                                     : ProcessImage(images[i], job, &buffers);
      std::lock_guard<std::mutex> g(lock);
      outcomes.push_back(r);
      if (job.progress) job.progress(r, outcomes.size(), images.size());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, job.threads); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  std::vector<std::string> notes;
  WriteBatchSummary({job.out}, job.out, job.shard, &notes);
  if (job.note)
    for (const auto& n : notes) job.note(n);
  return outcomes;
}

}  // namespace limbus
