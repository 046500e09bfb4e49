// A batch as a library user runs it (limbus/jobs/batch.h): two simulated disks
// in a folder, a report each and one summary; a second run resumes (skips
// both); shares and a merge of the shares give the plain run's summary rows.
#include "limbus/jobs/batch.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/hsd_test_file.h"
#include "limbus/common/errors.h"
#include "limbus/io/metadata.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"

namespace limbus {
namespace {

namespace fs = std::filesystem;

std::string Text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Two PNG disks with their sidecars (<stem>.meta.json beside each), a different seed each.
fs::path TwoDisks(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir / "in");
  for (int i = 0; i < 2; ++i) {
    DiskScenario sc = test::SmallScenario();
    sc.seed += static_cast<unsigned>(i);
    const SimulatedDisk sim = SimulateDisk(sc);
    const std::string stem = "disk" + std::to_string(i);
    EXPECT_TRUE(cv::imwrite((dir / "in" / (stem + ".png")).string(), sim.image));
    SaveImageMetadata(sim.metadata, dir / "in" / (stem + ".meta.json"));
  }
  return dir;
}

TEST(Batch, ALibraryUserRunsAFolderAndResumesIt) {
  const fs::path dir = TwoDisks("limbus_batch_job");
  BatchJob job;
  job.images = CollectBatchImages({(dir / "in").string()}, "");
  ASSERT_EQ(job.images.size(), 2u);  // the sidecars are not images
  EXPECT_EQ(job.images[0].id, "disk0.png");
  EXPECT_EQ(job.images[0].meta, dir / "in" / "disk0.meta.json");
  job.out = dir / "out";
  job.threads = 2;
  int calls = 0;
  job.progress = [&](const BatchOutcome&, std::size_t finished, std::size_t total) {
    ++calls;
    EXPECT_LE(finished, total);
  };
  const std::vector<BatchOutcome> first = RunBatch(job);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(calls, 2);
  for (const auto& o : first) EXPECT_TRUE(o.status == "ok" || o.status == "implausible") << o.id << ": " << o.reason;
  EXPECT_TRUE(fs::exists(job.out / "disk0.png.report.json"));
  const auto summary = nlohmann::json::parse(Text(job.out / "summary.json"));
  EXPECT_EQ(summary["format"], "limbus-batch-summary");
  EXPECT_EQ(summary["reports"], 2);
  const std::string csv = Text(job.out / "summary.csv");
  EXPECT_NE(csv.find("\ndisk0.png,ok,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\ndisk1.png,ok,"), std::string::npos) << csv;
  // Run again: both reports are there, nothing is redone, the summary is the same.
  const std::vector<BatchOutcome> second = RunBatch(job);
  ASSERT_EQ(second.size(), 2u);
  for (const auto& o : second) EXPECT_EQ(o.status, "skipped") << o.id;
  EXPECT_EQ(Text(job.out / "summary.csv"), csv);
}

TEST(Batch, TwoSharesMergedGiveThePlainRunsRows) {
  const fs::path dir = TwoDisks("limbus_batch_shards");
  const std::vector<BatchImage> all = CollectBatchImages({(dir / "in").string()}, "");
  std::vector<fs::path> dirs;
  for (const char* text : {"1/2", "2/2"}) {
    ShardRecord shard = ParseShard(text);
    BatchJob job;
    job.images = ShareOf(all, &shard);
    EXPECT_EQ(shard.images, 1u) << text;
    job.shard = shard;
    job.out = dir / ("shard" + std::string(1, text[0]));
    RunBatch(job);
    dirs.push_back(job.out);
  }
  // Only one share: refused, naming the missing one.
  try {
    CheckBatchShards({dirs[0]});
    ADD_FAILURE() << "one of two shares was merged";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shard 2/2 is missing"), std::string::npos) << e.what();
  }
  CheckBatchShards(dirs);
  EXPECT_EQ(WriteBatchSummary(dirs, dir / "merged"), 0u);
  const std::string csv = Text(dir / "merged" / "summary.csv");
  EXPECT_NE(csv.find("\ndisk0.png,ok,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\ndisk1.png,ok,"), std::string::npos) << csv;
  for (const char* bad : {"0/2", "3/2", "1/0", "a/b", "1/2x", "01/03", " 1/3", "1/ 3", "+1/3", "1/3/3"})
    EXPECT_THROW(ParseShard(bad), InputError) << bad;
  // Issue 39 W7, D3: a folder merged twice would count its images twice; --out among the folders merged would
  // lose that shard's summary.
  const auto refused = [&](const std::vector<fs::path>& folders, const fs::path& out, const std::string& needle) {
    try {
      CheckBatchShards(folders, out);
      ADD_FAILURE() << "merged: " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused({dirs[0], dirs[1], dirs[0]}, dir / "merged", "given twice to --merge");
  refused(dirs, dirs[0], "is one of the folders merged");
}

// Issue 39 W9: nothing on a manifest's line vanishes, nothing runs twice.
TEST(Batch, AManifestLineOfANonImageAFolderOrARepeatIsNamed) {
  const fs::path dir = TwoDisks("limbus_batch_manifest");
  const auto refused = [&](const std::string& lines, const std::string& needle) {
    std::ofstream(dir / "list.txt") << lines;
    try {
      CollectBatchImages({(dir / "list.txt").string()}, "");
      ADD_FAILURE() << "accepted: " << lines;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused("in/disk0.png\nnotes.txt\n", "list.txt: line 2: no such file notes.txt");
  std::ofstream(dir / "notes.txt") << "not an image\n";
  refused("in/disk0.png\nnotes.txt\n", "list.txt: line 2: notes.txt is not an image file limbus reads");
  refused("in\n", "list.txt: line 1: in is a folder");
  refused("in/disk0.png\n# again\nin/../in/disk0.png\n", "line 3: in/../in/disk0.png is already the image of line 1");
  std::ofstream(dir / "list.txt") << "in/disk0.png\nin/disk1.png  # with its sidecar beside it\n";
  EXPECT_EQ(CollectBatchImages({(dir / "list.txt").string()}, "").size(), 2u);
  // U6: a UTF-8 byte order mark, and a name with a space in double quotes.
  fs::create_directories(dir / "day 2");
  fs::copy_file(dir / "in" / "disk1.png", dir / "day 2" / "disk1.png");
  fs::copy_file(dir / "in" / "disk1.meta.json", dir / "day 2" / "disk1.meta.json");
  std::ofstream(dir / "list.txt") << "\xEF\xBB\xBFin/disk0.png\n\"day 2/disk1.png\"\n";
  const std::vector<BatchImage> quoted = CollectBatchImages({(dir / "list.txt").string()}, "");
  ASSERT_EQ(quoted.size(), 2u);
  EXPECT_EQ(quoted[1].files.front(), dir / "day 2" / "disk1.png");
}

// Issue 39 W6: a report the summary cannot use is named, not dropped silently.
TEST(Batch, AReportTheSummaryLeavesOutIsNamed) {
  const fs::path dir = TwoDisks("limbus_batch_stray");
  BatchJob job;
  job.images = CollectBatchImages({(dir / "in").string()}, "");
  job.out = dir / "out";
  std::vector<std::string> said;
  job.note = [&](const std::string& n) { said.push_back(n); };
  fs::create_directories(job.out);
  std::ofstream(job.out / "stray.report.json") << "{ not json";
  RunBatch(job);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_NE(said[0].find("left out " + (job.out / "stray.report.json").string()), std::string::npos) << said[0];
  const auto summary = nlohmann::json::parse(Text(job.out / "summary.json"));
  ASSERT_EQ(summary["notes"].size(), 1u);
  EXPECT_EQ(summary["notes"][0], said[0]);
  EXPECT_EQ(summary["reports"], 2);
}

// Himawari Standard Data in a folder: a band's segments are one image (the
// name less its _Sssnn field), another band another; --channel picks a band.
TEST(Batch, AFoldersHimawariSegmentsAreOneImageABand) {
  const fs::path dir = fs::temp_directory_path() / "limbus_batch_hsd";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto flat = [](int, int) { return std::uint16_t{2000}; };
  test::HsdSpec b11;
  test::WriteHsdSegment(dir, b11, 9, flat), test::WriteHsdSegment(dir, b11, 10, flat);
  test::HsdSpec b13 = b11;
  b13.band = 13;
  test::WriteHsdSegment(dir, b13, 10, flat);
  const std::vector<BatchImage> all = CollectBatchImages({dir.string()}, "");
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, "HS_H08_20200920_1110_B11_FLDK_R20");
  EXPECT_EQ(all[0].files.size(), 2u);
  EXPECT_EQ(all[1].id, "HS_H08_20200920_1110_B13_FLDK_R20");
  const std::vector<BatchImage> b13_only = CollectBatchImages({dir.string()}, "B13");
  ASSERT_EQ(b13_only.size(), 1u);
  EXPECT_EQ(b13_only[0].files.size(), 1u);
}

}  // namespace
}  // namespace limbus
