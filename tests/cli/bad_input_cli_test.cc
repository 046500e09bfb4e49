// Bad input as a hostile user gives it (issue 14): never a crash, never a
// hang, never a destroyed input, never half a result; a message naming the
// file and field, exit 2. Each test reproduces one row of the probe.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>

#include "cli_util.h"
#include "limbus/common/errors.h"
#include "limbus/disk/disk_pipeline.h"

namespace limbus {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A small simulated disk (400 x 400 frame camera) with its metadata, a report and points, in a fresh folder.
class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("limbus_bad_input_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    const std::string scenario = Path("s_scenario.json");
    std::ofstream(scenario) << FrameScenarioJson(400, 1100, R"("render": {"supersampling": 2})");
    image_ = Path("d.png"), meta_ = Path("d.meta.json");
    ASSERT_EQ(RunLimbus("simulate-disk --scenario " + scenario + " --image " + image_ + " --meta " + meta_ +
                        " --truth " + Path("t.json"))
                  .exit_status,
              0);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // Nothing but the named files is in the folder (no staging file left behind).
  void ExpectOnly(std::initializer_list<std::string> names) const {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir_)) found.push_back(e.path().filename().string());
    std::sort(found.begin(), found.end());
    std::vector<std::string> want(names);
    std::sort(want.begin(), want.end());
    EXPECT_EQ(found, want);
  }
  fs::path dir_;
  std::string image_, meta_;
};

// Row 6: an output naming an input, by the same or another spelling, or two outputs naming one file.
TEST_F(BadInput, AnOutputNeverOverwritesAnInputOrAnotherOutput) {
  const std::string image_before = ReadAll(image_), meta_before = ReadAll(meta_);
  const RunResult same = RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + image_);
  EXPECT_EQ(same.exit_status, 2) << same.output;
  EXPECT_TRUE(Contains(same.output, "is the same file as the input image")) << same.output;
  // Another spelling of the metadata file, and a hard link to the image.
  const std::string other_spelling = (dir_ / "." / "d.meta.json").string();
  EXPECT_EQ(
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report r.json --points " + other_spelling).exit_status, 2);
  fs::create_hard_link(image_, Path("link.png"));
  const RunResult link = RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") +
                                   " --screenshot " + Path("link.png"));
  EXPECT_EQ(link.exit_status, 2) << link.output;
  const RunResult twice =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --points " + Path("r.json"));
  EXPECT_EQ(twice.exit_status, 2) << twice.output;
  EXPECT_TRUE(Contains(twice.output, "--points and --report name the same file")) << twice.output;
  const RunResult sim_over_scenario =
      RunLimbus("simulate-disk --scenario " + Path("s_scenario.json") + " --image " + Path("x.png") + " --meta " +
                Path("s_scenario.json") + " --truth " + Path("y.json"));
  EXPECT_EQ(sim_over_scenario.exit_status, 2) << sim_over_scenario.output;
  // limbus view: its screenshot may not overwrite the image the report names.
  ASSERT_EQ(RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json")).exit_status, 0);
  const RunResult view = RunLimbus("view " + Path("r.json") + " --screenshot " + image_, /*without_display=*/true);
  EXPECT_EQ(view.exit_status, 2) << view.output;
  EXPECT_TRUE(Contains(view.output, "is the same file as the input the report's image")) << view.output;
  EXPECT_EQ(ReadAll(image_), image_before);
  EXPECT_EQ(ReadAll(meta_), meta_before);
  ExpectOnly({"d.png", "d.meta.json", "t.json", "s_scenario.json", "link.png", "r.json"});
}

// Row 7: a failure after some outputs were produced leaves none of them.
TEST_F(BadInput, AFailingCommandLeavesNoPartialResult) {
  // The screenshot size is read after the report and points are made.
  const RunResult bad_size =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --points " + Path("p.csv") +
                    " --screenshot " + Path("qa.png") + " --size 10x10",
                /*without_display=*/true);
  EXPECT_EQ(bad_size.exit_status, 2) << bad_size.output;
  // An output in a folder that does not exist fails before any work.
  const RunResult no_folder =
      RunLimbus("simulate-disk --scenario " + Path("s_scenario.json") + " --image " + Path("x.png") + " --meta " +
                Path("x.json") + " --truth " + Path("missing/t.json"));
  EXPECT_EQ(no_folder.exit_status, 2) << no_folder.output;
  EXPECT_TRUE(Contains(no_folder.output, "does not exist")) << no_folder.output;
  ExpectOnly({"d.png", "d.meta.json", "t.json", "s_scenario.json"});
  // And a good run leaves exactly its outputs, the report naming a points file that exists.
  ASSERT_EQ(
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --points " + Path("p.csv"))
          .exit_status,
      0);
  ExpectOnly({"d.png", "d.meta.json", "t.json", "s_scenario.json", "r.json", "p.csv"});
}

// Row 1: a points file with NaN in a kept row (it crashed the coverage overlay).
TEST_F(BadInput, NonFiniteOrTextInThePointsFileIsNamedNotDrawn) {
  ASSERT_EQ(
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --points " + Path("p.csv"))
          .exit_status,
      0);
  std::string csv = ReadAll(Path("p.csv"));
  const size_t row = csv.find('\n') + 1;  // line 2: the first point
  csv.replace(row, csv.find(',', row) - row, "nan");
  std::ofstream(Path("p.csv"), std::ios::binary) << csv;
  const RunResult r = RunLimbus("view " + Path("r.json") + " --screenshot " + Path("qa.png") + " --size 300x300",
                                /*without_display=*/true);
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(Contains(r.output, Path("p.csv") + ": line 2: column 'column': expected a finite number")) << r.output;
  EXPECT_FALSE(fs::exists(Path("qa.png")));
}

// Row 2: a window without a display waited forever on a private Xvfb.
TEST_F(BadInput, AWindowWithoutADisplayIsRefusedNotWaitedFor) {
  ASSERT_EQ(RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json")).exit_status, 0);
  // `timeout` turns a hang into exit status 124 instead of a stuck test.
  const RunResult r = RunLimbus("view " + Path("r.json"), /*without_display=*/true, "", "timeout 60");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(Contains(r.output, "a window needs an X display")) << r.output;
  EXPECT_TRUE(Contains(r.output, "--screenshot")) << r.output;
}

// The CLI's range of a pipeline option is the library's (disk_option_ranges):
// the same text in both refusals, and the same bound (a degree of 5 runs).
TEST_F(BadInput, TheCliChecksThePipelinesOwnRanges) {
  const RunResult cli =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --degree 6");
  EXPECT_EQ(cli.exit_status, 2) << cli.output;
  const std::string text = disk_option_ranges::kPolynomialDegree.Text();  // "a number in [1, 5]"
  EXPECT_TRUE(Contains(cli.output, "--degree: expected " + text + ", got 6")) << cli.output;
  DiskPipelineOptions o;
  o.polynomial_degree = 6;
  try {
    o.Check();
    ADD_FAILURE() << "Check() let a degree of 6 through";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(e.what(), "'polynomial_degree': expected " + text + ", got 6")) << e.what();
  }
  const RunResult five =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r5.json") + " --degree 5");
  EXPECT_NE(five.exit_status, 2) << five.output;
}

// Row 8: out-of-range numbers on the command line.
TEST_F(BadInput, NotANumberAndNegativeSeedsAreRefused) {
  const RunResult nan =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --limb-height-m nan");
  EXPECT_EQ(nan.exit_status, 2) << nan.output;
  EXPECT_TRUE(Contains(nan.output, "--limb-height-m: expected a number in [0, 200000] m, got nan")) << nan.output;
  EXPECT_FALSE(fs::exists(Path("r.json")));
  // CLI11's own Range lets NaN through (every comparison with it is false): each such option names itself.
  for (const char* bad : {"--max-limb-sun-zenith-deg nan", "--max-limb-sun-zenith-deg inf"}) {
    const RunResult r =
        RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " " + std::string(bad));
    EXPECT_EQ(r.exit_status, 2) << bad << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, "--max-limb-sun-zenith-deg: expected a number in [0, 180] deg, got")) << r.output;
  }
  const RunResult drift = RunLimbus("simulate-day --scenario " + Path("s_scenario.json") + " --out " + Path("day") +
                                    " --images 2 --pitch-drift nan");
  EXPECT_EQ(drift.exit_status, 2) << drift.output;
  EXPECT_TRUE(Contains(drift.output, "--pitch-drift: expected a number in [-3600, 3600], got nan")) << drift.output;
  EXPECT_FALSE(fs::exists(Path("day")));
  // Issue 39, U9: the range is said plainly (CLI11's NonNegativeNumber wrote DBL_MAX in 309 digits).
  for (const std::string& args : {std::string("targets simulate --table 1 --variants 1 --seed=-1"),
                                  "simulate-disk --scenario " + Path("s_scenario.json") + " --image " + Path("x.png") +
                                      " --meta " + Path("x.json") + " --truth " + Path("x.t.json") + " --seed 1.5"}) {
    const RunResult seed = RunLimbus(args);
    EXPECT_EQ(seed.exit_status, 2) << seed.output;
    EXPECT_TRUE(Contains(seed.output, "--seed: expected a whole number >= 0, got ")) << seed.output;
    EXPECT_LT(seed.output.size(), 300u) << seed.output;
  }
}

// An option that cannot act on this input is refused, not ignored: a channel
// of a one-channel file would be silently another, and the QA view's options
// without --screenshot would be silently unused.
TEST_F(BadInput, OptionsThatWouldBeIgnoredAreRefused) {
  const std::string disk = "disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json");
  const RunResult channel = RunLimbus(disk + " --channel VIS006");
  EXPECT_EQ(channel.exit_status, 2) << channel.output;
  EXPECT_TRUE(Contains(channel.output, "--channel VIS006: " + image_ + " is PNG/TIFF, which holds one channel"))
      << channel.output;
  for (const std::string& option : std::vector<std::string>{"--size 800x800", "--overlay example.limb-ticks",
                                                            "--no-default-overlays", "--layout " + Path("l.json")}) {
    const RunResult r = RunLimbus(disk + " " + option);
    EXPECT_EQ(r.exit_status, 2) << option << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, option.substr(0, option.find(' ')) + " requires --screenshot")) << r.output;
  }
  const RunResult batch = RunLimbus("batch --out " + Path("b") + " --size 800x800 " + image_);
  EXPECT_EQ(batch.exit_status, 2) << batch.output;
  EXPECT_TRUE(Contains(batch.output, "--size requires --screenshots")) << batch.output;
  // A chips file asks for the landmarks: with --measure limb, or where the default is the limb (a PNG with a
  // sidecar), there are none to write.
  for (const std::string& measure : {std::string(" --measure limb"), std::string()}) {
    const RunResult chips = RunLimbus(disk + " --chips " + Path("c.csv") + measure);
    EXPECT_EQ(chips.exit_status, 2) << chips.output;
    EXPECT_TRUE(Contains(chips.output, "--chips: ")) << chips.output;
  }
  const RunResult measure = RunLimbus(disk + " --measure coasts");
  EXPECT_EQ(measure.exit_status, 2) << measure.output;
  EXPECT_TRUE(Contains(measure.output, "--measure")) << measure.output;
  ExpectOnly({"d.png", "d.meta.json", "t.json", "s_scenario.json"});
}

// The navigation out: a frame camera is no CGMS fixed grid, and a sidecar is read only for an area (no GeoTIFF).
TEST_F(BadInput, AnAreaOfAFrameCameraOrASidecarWithoutOneIsRefused) {
  const RunResult frame = RunLimbus("meta " + meta_ + " --area " + Path("a.yaml"));
  EXPECT_EQ(frame.exit_status, 2) << frame.output;
  EXPECT_TRUE(Contains(frame.output, "is not a CGMS geos grid")) << frame.output;
  const RunResult disk = RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") +
                                   " --corrected-meta " + Path("c.json") + " --area " + Path("a.yaml"));
  EXPECT_EQ(disk.exit_status, 2) << disk.output;
  EXPECT_TRUE(Contains(disk.output, "is not a CGMS geos grid")) << disk.output;
  const RunResult tiff =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --geotiff " + Path("g.tif"));
  EXPECT_EQ(tiff.exit_status, 2) << tiff.output;
  EXPECT_TRUE(Contains(tiff.output, "is not a CGMS geos grid")) << tiff.output;
  const RunResult side = RunLimbus("meta " + meta_ + " --area " + Path("a.yaml") + " --geotiff " + Path("g.tif"));
  EXPECT_EQ(side.exit_status, 2) << side.output;
  EXPECT_TRUE(Contains(side.output, "is a sidecar: the file needs the image")) << side.output;
  const RunResult cf = RunLimbus("meta " + meta_ + " --area " + Path("a.yaml") + " --netcdf " + Path("g.nc"));
  EXPECT_EQ(cf.exit_status, 2) << cf.output;
  EXPECT_TRUE(Contains(cf.output, "--netcdf: ")) << cf.output;
  const RunResult cf_frame =
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --netcdf " + Path("g.nc"));
  EXPECT_EQ(cf_frame.exit_status, 2) << cf_frame.output;
  EXPECT_TRUE(Contains(cf_frame.output, "is not a CGMS geos grid")) << cf_frame.output;
  const RunResult bare = RunLimbus("meta " + meta_);
  EXPECT_EQ(bare.exit_status, 2) << bare.output;
  EXPECT_TRUE(Contains(bare.output, "a sidecar is read for --area")) << bare.output;
  ExpectOnly({"d.png", "d.meta.json", "t.json", "s_scenario.json"});  // nothing half-written
}

// A PNG whose header is read back by hand: 8-bit grey, the given size, one tiny IDAT.
void WritePngHeader(const std::string& path, std::uint32_t width, std::uint32_t height) {
  auto be32 = [](std::uint32_t v) {
    return std::string{char(v >> 24), char((v >> 16) & 255), char((v >> 8) & 255), char(v & 255)};
  };
  std::ofstream out(path, std::ios::binary);
  out << std::string("\x89PNG\r\n\x1a\n", 8) << be32(13) << "IHDR" << be32(width) << be32(height)
      << std::string("\x08\x00\x00\x00\x00", 5) << be32(0);  // the CRC is not checked before the size
}

// Row 8: inputs that asked for too much, or too little.
// Row 4: well-formed input whose result cannot be right -- a disk clipped by the
// frame, metadata with the distance doubled, a satellite 20 000 km off the
// equator -- gives a quality error and exit 3, never a silent number; the
// report is still written, with the reasons in its quality block.
TEST_F(BadInput, AnImplausibleResultIsExitThreeWithItsReasons) {
  const std::string scenario = Path("clip_scenario.json");
  std::ofstream(scenario) << FrameScenarioJson(400, 1100, R"("render": {"supersampling": 2})");
  const std::string clipped = Path("clip.png"), clipped_meta = Path("clip.meta.json");
  ASSERT_EQ(RunLimbus("simulate-disk --scenario " + scenario + " --image " + clipped + " --meta " + clipped_meta +
                      " --truth " + Path("ct.json") + " --roll-arcsec=3000")
                .exit_status,
            0);
  nlohmann::json meta = nlohmann::json::parse(ReadAll(meta_));
  meta["satellite"] = {{"subsatellite_lon_deg", 10}, {"distance_m", 2 * 42164000.0}};
  std::ofstream(Path("far.meta.json")) << meta.dump();
  const double z = 20000e3, rho = std::sqrt(42164e3 * 42164e3 - z * z), lon = 10.0 * 3.14159265358979 / 180.0;
  meta["satellite"] = {{"position_ecef_m", {rho * std::cos(lon), rho * std::sin(lon), z}}};
  std::ofstream(Path("north.meta.json")) << meta.dump();
  for (const auto& [image, m] : {std::pair{clipped, clipped_meta}, std::pair{image_, Path("far.meta.json")},
                                 std::pair{image_, Path("north.meta.json")}}) {
    const std::string report = Path("r.json");
    fs::remove(report);
    const RunResult r = RunLimbus("disk " + image + " --meta " + m + " --report " + report);
    EXPECT_EQ(r.exit_status, 3) << m << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, "implausible") || Contains(r.output, "cannot geo-reference")) << r.output;
    if (fs::exists(report)) {
      const auto j = nlohmann::json::parse(ReadAll(report));
      EXPECT_FALSE(j["quality"]["ok"].get<bool>()) << m;
      EXPECT_FALSE(j["quality"]["errors"].empty()) << m;
    }
  }
  // The same image with its own metadata is fine.
  EXPECT_EQ(RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("good.json")).exit_status, 0);
}

// Issue 39, H1: a FIFO (or a device) as the image, the sidecar, a batch input
// or a report's points file blocked forever (opening a FIFO waits for a
// writer); each is now refused at once, naming the file. `timeout 20` turns a
// hang into a failure of this test rather than of the suite.
TEST_F(BadInput, AFifoIsRefusedNotWaitedFor) {
  const std::string fifo = Path("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string refused = fifo + ": the ";
  const std::string regular = "is not a regular file";
  for (const std::string& args : {"disk " + fifo + " --report " + Path("r1.json"),
                                  "disk " + image_ + " --meta " + fifo + " --report " + Path("r2.json"),
                                  "batch " + fifo + " --out " + Path("b"), "meta " + fifo}) {
    const RunResult r = RunLimbus(args, false, "", "timeout 20");
    EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, refused) && Contains(r.output, regular)) << args << "\n" << r.output;
  }
  // A report whose points file is the FIFO: the view says so and draws the rest.
  ASSERT_EQ(
      RunLimbus("disk " + image_ + " --meta " + meta_ + " --report " + Path("r.json") + " --points " + Path("p.csv"))
          .exit_status,
      0);
  std::string report = ReadAll(Path("r.json"));
  const std::string points_key = "\"points_file\": \"" + Path("p.csv") + "\"";
  ASSERT_TRUE(Contains(report, points_key)) << report.substr(0, 400);
  report.replace(report.find(points_key), points_key.size(), "\"points_file\": \"" + fifo + "\"");
  std::ofstream(Path("r_fifo.json")) << report;
  const RunResult v =
      RunLimbus("view " + Path("r_fifo.json") + " --screenshot " + Path("v.png"), true, "", "timeout 20");
  EXPECT_NE(v.exit_status, 124) << v.output;  // 124: timeout's, a hang
  EXPECT_TRUE(Contains(v.output, regular)) << v.output;
  // S3: a points file past the JSON files' limit (sparse: no disk used) is refused by its size.
  {
    std::ofstream(Path("big.csv")) << "";
    fs::resize_file(Path("big.csv"), (256ull << 20) + 1);
  }
  report.replace(report.find(fifo), fifo.size(), Path("big.csv"));
  std::ofstream(Path("r_big.json")) << report;
  const RunResult big = RunLimbus("view " + Path("r_big.json") + " --screenshot " + Path("v2.png"), true);
  EXPECT_TRUE(Contains(big.output, "the points file is 256 MiB, more than the 256 MiB limit")) << big.output;
}

// Issue 39, D1: the SEVIRI prologue limbus finds beside the segments is an
// input too: an output naming it is refused and the prologue is left as it was.
TEST_F(BadInput, ThePrologueFoundBesideTheSegmentsIsNeverOverwritten) {
  const fs::path real = fs::path(LIMBUS_SOURCE_DIR) / "tests/data/realdata";
  for (const char* name : {"H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__",
                           "H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__",
                           "H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__"})
    fs::copy_file(real / name, dir_ / name);
  const std::string pro = Path("H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__");
  const std::string segments = Path("H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__") + " " +
                               Path("H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__");
  const std::string before = ReadAll(pro);
  for (const std::string& args : {"disk " + segments + " --report " + pro,
                                  "disk " + segments + " --report " + Path("r.json") + " --points " + pro,
                                  "meta " + segments + " --out " + pro}) {
    const RunResult r = RunLimbus(args);
    EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.output;
    EXPECT_TRUE(Contains(r.output, "is the same file as the input file read")) << r.output;
    EXPECT_EQ(ReadAll(pro), before) << args;
  }
}

// Issue 39, C2 and C1: a 244-character input name aborted the whole batch
// (its outputs' names pass NAME_MAX), and so did a failure note that could
// not be written. Now the long name gets a shortened id and runs with the
// rest; a lost note ends the run with exit 2 naming the image and the cause,
// after the summary of what was done.
TEST_F(BadInput, ALongNameOrALostFailureNoteNeverAbortsABatch) {
  const fs::path in = dir_ / "in";
  fs::create_directories(in);
  const std::string long_stem(244, 'a');
  fs::copy_file(image_, in / (long_stem + ".png"));
  fs::copy_file(meta_, in / (long_stem + ".meta.json"));
  fs::copy_file(image_, in / "short.png");
  fs::copy_file(meta_, in / "short.meta.json");
  const RunResult r = RunLimbus("batch " + in.string() + " --out " + Path("out"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "2 images: 2 done")) << r.output;
  // bad.png has no sidecar (it fails), and its note's name is taken by a folder.
  fs::copy_file(image_, in / "bad.png");
  fs::create_directories(dir_ / "out2" / "bad.png.failed.txt");
  const RunResult lost = RunLimbus("batch " + in.string() + " --out " + Path("out2"));
  EXPECT_EQ(lost.exit_status, 2) << lost.output;
  EXPECT_TRUE(Contains(lost.output, "bad.png failed (") &&
              Contains(lost.output, "its failure note could not be written"))
      << lost.output;
  EXPECT_TRUE(fs::exists(dir_ / "out2" / "summary.csv"));
  EXPECT_TRUE(Contains(ReadAll(dir_ / "out2" / "summary.csv"), "short.png,"));
  // S4: a cell that a spreadsheet would evaluate (= + - @) gets a leading ' in
  // summary.csv: an id "-x.png", and a reason that starts with a relative input
  // name "=2+3.png" (its missing sidecar's).
  fs::create_directories(dir_ / "in3");
  fs::copy_file(image_, dir_ / "in3" / "-x.png");  // no sidecar: a failed row
  RunLimbus("batch " + (dir_ / "in3").string() + " --out " + Path("out3"));
  EXPECT_TRUE(Contains(ReadAll(dir_ / "out3" / "summary.csv"), "\n'-x.png,")) << ReadAll(dir_ / "out3" / "summary.csv");
  fs::copy_file(image_, dir_ / "=2+3.png");
  RunLimbus("batch =2+3.png --out out4", false, "", "cd " + dir_.string() + " &&");
  const std::string csv = ReadAll(dir_ / "out4" / "summary.csv");
  EXPECT_TRUE(Contains(csv, ",failed,'=2+3.meta.json: cannot open")) << csv;
  EXPECT_FALSE(Contains(csv, ",=")) << csv;
}

TEST_F(BadInput, HugeOrTinyInputsAreRefusedWithTheirSize) {
  WritePngHeader(Path("huge.png"), 100000, 100000);
  const RunResult huge = RunLimbus("disk " + Path("huge.png") + " --meta " + meta_ + " --report " + Path("r.json"));
  EXPECT_EQ(huge.exit_status, 2) << huge.output;
  EXPECT_TRUE(Contains(huge.output, "the PNG header says 100000 x 100000 pixels, more than the limit")) << huge.output;
  // A 1 x 1 image and its metadata: well formed, but no limb to work on (exit 3, not an OpenCV assertion).
  cv::imwrite(Path("one.png"), cv::Mat(1, 1, CV_8U, cv::Scalar(128)));
  nlohmann::json meta = nlohmann::json::parse(std::ifstream(meta_));
  meta["image"]["width_px"] = 1;
  meta["image"]["height_px"] = 1;
  meta.erase("scans");
  std::ofstream(Path("one.meta.json")) << meta.dump();
  const RunResult one =
      RunLimbus("disk " + Path("one.png") + " --meta " + Path("one.meta.json") + " --report " + Path("r.json"));
  EXPECT_EQ(one.exit_status, 3) << one.output;
  EXPECT_TRUE(Contains(one.output, "needs at least 8 x 8")) << one.output;
  // A device that never ends, given as metadata: refused before any read (issue 39, H1).
  const RunResult zero = RunLimbus("disk " + image_ + " --meta /dev/zero --report " + Path("r.json"));
  EXPECT_EQ(zero.exit_status, 2) << zero.output;
  EXPECT_TRUE(Contains(zero.output, "/dev/zero: the metadata file is not a regular file")) << zero.output;
  // A regular file past the limit (sparse: no disk used): read to the limit, then refused.
  {
    std::ofstream(Path("huge.meta.json")) << "";
    fs::resize_file(Path("huge.meta.json"), (256ull << 20) + 1);
  }
  const RunResult long_meta =
      RunLimbus("disk " + image_ + " --meta " + Path("huge.meta.json") + " --report " + Path("r.json"));
  EXPECT_EQ(long_meta.exit_status, 2) << long_meta.output;
  EXPECT_TRUE(Contains(long_meta.output, "huge.meta.json: the metadata file is larger than 256 MiB"))
      << long_meta.output;
  // A scenario the schema allows but no memory holds: 2^20 x 2^20 pixels.
  nlohmann::json scenario = nlohmann::json::parse(std::ifstream(Path("s_scenario.json")));
  scenario["metadata"]["image"]["width_px"] = 1 << 20;
  scenario["metadata"]["image"]["height_px"] = 1 << 20;
  std::ofstream(Path("big_scenario.json")) << scenario.dump();
  const RunResult big = RunLimbus("simulate-disk --scenario " + Path("big_scenario.json") + " --image " +
                                  Path("x.png") + " --meta " + Path("x.json") + " --truth " + Path("y.json"));
  EXPECT_EQ(big.exit_status, 2) << big.output;
  EXPECT_TRUE(Contains(big.output, "more than the limit of 268435456")) << big.output;
  EXPECT_FALSE(fs::exists(Path("r.json")));
}

// Rows 3 and 5, and --method all: targets solve on rays that are reversed,
// from a camera inside the Earth, too few for the law of sines, or many.
class BadRays : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("limbus_bad_rays_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    ASSERT_EQ(RunLimbus("targets simulate --table 1 --variants 1 --write-obs " + Path("obs.json")).exit_status, 0);
    obs_ = nlohmann::json::parse(std::ifstream(Path("obs.json")));
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const nlohmann::json& j) const {
    std::ofstream(Path(name)) << j.dump();
    return Path(name);
  }
  fs::path dir_;
  nlohmann::json obs_;
};

TEST_F(BadRays, ReversedDirectionsPutTheTargetBehindTheCameras) {
  nlohmann::json reversed = obs_;
  for (auto& e : reversed["exposures"])
    for (auto& c : e["direction"]) c = -c.get<double>();
  // Collinearity finds the same lines, so the true target, now behind every camera.
  const RunResult lines = RunLimbus("targets solve " + Write("reversed.json", reversed) + " --method collinearity");
  EXPECT_EQ(lines.exit_status, 2) << lines.output;
  EXPECT_TRUE(Contains(lines.output, "behind the camera of 12 of 12 rays")) << lines.output;
  // The law of sines follows the reversed rays out into space (it was 1357 km up, exit 0).
  const RunResult sines = RunLimbus("targets solve " + Path("reversed.json") + " --method sines");
  EXPECT_EQ(sines.exit_status, 2) << sines.output;
  EXPECT_TRUE(Contains(sines.output, "m above the WGS84 ellipsoid, not a ground target")) << sines.output;
  // All methods: none can, and the command says so.
  const RunResult all = RunLimbus("targets solve " + Path("reversed.json"));
  EXPECT_EQ(all.exit_status, 2) << all.output;
  EXPECT_TRUE(Contains(all.output, "no method could estimate the target")) << all.output;
}

TEST_F(BadRays, ACameraInsideTheEarthIsNamed) {
  nlohmann::json inside = obs_;
  inside["exposures"][3]["camera_position_m"] = {0, 0, 0};
  const RunResult r = RunLimbus("targets solve " + Write("inside.json", inside));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(Contains(r.output, "field 'exposures[3].camera_position_m': the camera is inside the Earth")) << r.output;
}

TEST_F(BadRays, MethodAllRunsEveryMethodThatCanAndSaysWhichCouldNot) {
  nlohmann::json two = obs_;
  two["exposures"] = nlohmann::json::array({obs_["exposures"][0], obs_["exposures"][11]});
  const RunResult r = RunLimbus("targets solve " + Write("two.json", two) + " --report " + Path("two.report.json"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "sines         not estimated: law of sines: no usable pair")) << r.output;
  const auto report = nlohmann::json::parse(std::ifstream(Path("two.report.json")));
  EXPECT_TRUE(report["estimates"].contains("collinearity"));
  EXPECT_TRUE(report["estimates"].contains("optimal"));
  EXPECT_FALSE(report["estimates"].contains("sines"));
  EXPECT_TRUE(report["not_estimated"].contains("sines"));
  // Asked for alone, the law of sines on two rays is an error.
  EXPECT_EQ(RunLimbus("targets solve " + Path("two.json") + " --method sines").exit_status, 2);
}

TEST_F(BadRays, ManyRaysAreSolvedInLinearTimeAndTheQuadraticMethodSaysSo) {
  // 20 000 rays: the earlier all-pairs parallel test made this 2 10^8 atan2
  // calls; the law of sines' pair rule is quadratic and refuses.
  nlohmann::json many = obs_;
  many["exposures"] = nlohmann::json::array();
  for (int k = 0; k < 20000 / 12 + 1; ++k)
    for (const auto& e : obs_["exposures"]) many["exposures"].push_back(e);
  const RunResult r = RunLimbus("targets solve " + Write("many.json", many), false, "", "timeout 120");
  EXPECT_EQ(r.exit_status, 0) << r.output.substr(0, 2000);
  EXPECT_TRUE(Contains(r.output, "20004 rays")) << r.output.substr(0, 2000);
  EXPECT_TRUE(Contains(r.output, "more than the limit of")) << r.output.substr(0, 2000);
  EXPECT_TRUE(Contains(r.output, "collinearity  x")) << r.output.substr(0, 2000);
}

}  // namespace
}  // namespace limbus

namespace limbus {
namespace {

// Issue 39, D4/D5: batch ids never collide and a report is "done" only for
// its own image. "a b.png" and "a_b.png" (and "ä.png", "ö.png") were one id:
// 4 images, 2 rows; a second day's folder into the first day's --out was
// skipped as done, its summary the first day's; x.png of two folders in one
// run was one two-file image.
TEST_F(BadInput, BatchIdsNeverMixTwoImages) {
  const fs::path in = dir_ / "in";
  fs::create_directories(in);
  for (const char* name : {"a b", "a_b", "\xC3\xA4", "\xC3\xB6"}) {  // a b, a_b, ä, ö
    fs::copy_file(image_, in / (std::string(name) + ".png"));
    fs::copy_file(meta_, in / (std::string(name) + ".meta.json"));
  }
  const RunResult four = RunLimbus("batch " + in.string() + " --out " + Path("out"));
  EXPECT_EQ(four.exit_status, 0) << four.output;
  EXPECT_TRUE(Contains(four.output, "4 images: 4 done")) << four.output;
  std::istringstream csv(ReadAll(dir_ / "out" / "summary.csv"));
  int rows = -1;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 4);
  // Run again: the same images are done.
  const RunResult again = RunLimbus("batch " + in.string() + " --out " + Path("out"));
  EXPECT_TRUE(Contains(again.output, "4 images: 0 done, 4 already done")) << again.output;
  // Another day's folder of the same file names into the same --out: refused, nothing replaced.
  const fs::path day2 = dir_ / "day2";
  fs::create_directories(day2);
  fs::copy_file(image_, day2 / "a_b.png");
  fs::copy_file(meta_, day2 / "a_b.meta.json");
  const std::string before = ReadAll(dir_ / "out" / "a_b.png.report.json");
  const RunResult other = RunLimbus("batch " + day2.string() + " --out " + Path("out"));
  EXPECT_EQ(other.exit_status, 2) << other.output;
  EXPECT_TRUE(Contains(other.output, "a_b.png.report.json is the report of") &&
              Contains(other.output, "give another --out"))
      << other.output;
  EXPECT_EQ(ReadAll(dir_ / "out" / "a_b.png.report.json"), before);
  // The two folders in one run: x.png of each would be one image.
  const RunResult both = RunLimbus("batch " + in.string() + " " + day2.string() + " --out " + Path("out5"));
  EXPECT_EQ(both.exit_status, 2) << both.output;
  EXPECT_TRUE(Contains(both.output, "would be one image under the id a_b.png")) << both.output;
}

}  // namespace
}  // namespace limbus
