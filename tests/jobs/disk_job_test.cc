// A disk job as a library user runs it (limbus/jobs/disk_job.h): the same
// read, estimate choice and pipeline as `limbus disk`.
#include "limbus/jobs/disk_job.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace limbus {
namespace {

bool HasNoteStartingWith(const ImageInput& in, const std::string& start) {
  for (const auto& n : in.notes)
    if (n.rfind(start, 0) == 0) return true;
  return false;
}

// A rectified product's fixed projection gives the distance: the size measures the limb height.
TEST(DiskJob, AnHritSegmentWithoutASidecarMeasuresTheLimbHeight) {
  DiskJob job;
  job.files = {test::RealFile(test::kB11)};
  const DiskRun run = RunDiskJob(job);
  ASSERT_TRUE(run.failure.empty()) << run.failure;
  EXPECT_EQ(run.input.container, ImageFormat::kHrit);
  EXPECT_EQ(run.options.estimate, SizeParameter::kLimbHeight);
  EXPECT_EQ(run.estimate_why, "default: the JMA HRIT navigation fixes the distance");
  EXPECT_TRUE(HasNoteStartingWith(run.input, "the disk's size measures the limb-height (default"));
  EXPECT_EQ(run.report.estimate.size, SizeParameter::kLimbHeight);
  EXPECT_GT(run.report.counts.at(PointFlag::kKept), 1000);  // 71 deg of a 1375 px limb
}

TEST(DiskJob, AnEstimateGivenIsKeptAndSaidSo) {
  DiskJob job;
  job.files = {test::RealFile(test::kB11)};
  job.pipeline.estimate = SizeParameter::kAltitude;
  job.estimate_given = true;
  const DiskRun run = RunDiskJob(job);
  EXPECT_EQ(run.options.estimate, SizeParameter::kAltitude);
  EXPECT_TRUE(HasNoteStartingWith(run.input, "the disk's size measures the altitude (--estimate)"));
}

TEST(DiskJob, APngWithoutASidecarIsAnInputErrorNamingTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "limbus_disk_job";
  std::filesystem::create_directories(dir);
  const auto png = dir / "grey.png";
  cv::imwrite(png.string(), cv::Mat(16, 16, CV_8UC1, cv::Scalar(0)));
  DiskJob job;
  job.files = {png};
  try {
    RunDiskJob(job);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(png.string() + ": a PNG/TIFF file carries no navigation"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace limbus
