// GOES-R ABI netCDF: no real ABI file fits in the repository, so each test
// writes one with libnetcdf, with the variable names and attributes of the
// GOES-R Product User Guide (PUG, vol. 3, L1b Rad; fixed grid section 5.1.2),
// and checks the navigation against the PUG's worked example:
// x = -0.024052 rad, y = 0.095340 rad from 75.0 W is 33.846162 N, 84.690932 W.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <netcdf.h>

#include "abi_disk_file.h"
#include "abi_test_file.h"
#include "band_read_checks.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "test_util.h"

namespace limbus {
namespace {

using test::Grid;
using test::WriteAbiFile;

TEST(GoesNetcdf, NavigationReproducesThePugWorkedExample) {
  Grid grid;
  grid.time_coverage_start = "2017-09-28T11:55:21.7Z";
  const ImageInput in = ReadImageInput({WriteAbiFile("pug", grid)});
  EXPECT_EQ(in.format, "GOES-R ABI netCDF");
  EXPECT_EQ(in.instrument, "ABI");
  ASSERT_TRUE(in.slot_utc);  // the scan's start, as the file names it; utc below is its mid-scan t
  EXPECT_EQ(in.slot_utc->ToIso8601(), "2017-09-28T11:55:21.700Z");
  ASSERT_TRUE(in.metadata);
  const ImageMetadata& m = *in.metadata;
  EXPECT_EQ(m.width_px, 512);
  EXPECT_EQ(m.band, Band::kInfrared);  // 10.33 um
  EXPECT_EQ(m.utc.ToIso8601(), "2017-09-28T12:00:00.500Z");
  const auto g = m.Geometry().GeodeticFromPixel({234.0, 241.0});
  ASSERT_TRUE(g.has_value());
  // The PUG gives 6 decimals: +-5e-7 deg of rounding.
  EXPECT_NEAR(DegFromRad(g->lat_rad), 33.846162, 1e-6);
  EXPECT_NEAR(DegFromRad(g->lon_rad), -84.690932, 1e-6);
  const PixelLookup back = m.Geometry().PixelFromGeodetic({RadFromDeg(-84.690932), RadFromDeg(33.846162), 0.0});
  ASSERT_EQ(back.visibility, Visibility::kVisible);
  // 1e-6 deg on the ground at this range is under 1e-3 of a 2 km pixel.
  EXPECT_NEAR(back.pixel.x(), 234.0, 1e-3);
  EXPECT_NEAR(back.pixel.y(), 241.0, 1e-3);
  EXPECT_NEAR(m.satellite.distance_m(), 35786023.0 + 6378137.0, 1e-6);
  EXPECT_EQ(in.image.at<std::uint16_t>(0, 0), 0);  // the fill value
  EXPECT_EQ(in.image.at<std::uint16_t>(5, 5), 500);
}

// Rad is a short with _Unsigned "true": its bits land in the image as they are
// (no conversion by libnetcdf), so a value above 32767 -- a negative short --
// reads as itself; DQF (a byte) is counted into a note.
TEST(GoesNetcdf, UnsignedShortsAbove32767AndTheQualityFlagsReadAsStored) {
  Grid g;
  g.value_1_1 = 40000;
  g.dqf_1_1 = 2;
  const ImageInput in = ReadImageInput({WriteAbiFile("unsigned", g)});
  EXPECT_EQ(in.image.at<std::uint16_t>(1, 1), 40000);
  EXPECT_EQ(in.image.at<std::uint16_t>(5, 5), 500);
  EXPECT_EQ(in.image.at<std::uint16_t>(0, 0), 0);  // the fill value
  bool dqf_noted = false;
  for (const std::string& note : in.notes)
    dqf_noted |= note.rfind("DQF: 262143 good, 0 conditionally usable, 1 out of range,", 0) == 0;
  EXPECT_TRUE(dqf_noted) << ::testing::PrintToString(in.notes);
}

// ReadOptions::wanted (the disk pipeline's limb band): only the rectangles of
// whole chunks that hold the wanted pixels are read, every other pixel is 0.
// Wanted: lines 100-139, columns 10-19 and 300-329. Chunked 64 x 64, that is
// lines 64-191 and columns 0-63 and 256-383; stored contiguously, exactly the
// wanted columns over blocks of 64 lines.
TEST(GoesNetcdf, OnlyTheWantedPixelsChunksAreRead) {
  ReadOptions wanted;
  wanted.wanted = [](const ImageMetadata& m) {
    std::vector<LineSpans> w(static_cast<std::size_t>(m.height_px));
    for (int n = 100; n < 140; ++n) w[static_cast<std::size_t>(n)] = {{{{10, 20}, {300, 330}}}, 2};
    return std::optional(w);
  };
  for (const int chunk : {64, 0}) {
    SCOPED_TRACE(chunk);
    Grid g;
    g.gradient = true;
    g.chunk = chunk;
    const auto path = WriteAbiFile("wanted" + std::to_string(chunk), g);
    const ImageInput full = ReadImageInput({path});
    const ImageInput part = ReadImageInput({path}, wanted);
    EXPECT_FALSE(full.wanted_only);
    EXPECT_TRUE(part.wanted_only);
    long long wrong = 0, read = 0;
    for (int n = 0; n < g.rows; ++n)
      for (int c = 0; c < g.columns; ++c) {
        const bool lines = n >= 64 && n < 192;
        const bool columns = chunk > 0 ? c < 64 || (c >= 256 && c < 384) : (c >= 10 && c < 20) || (c >= 300 && c < 330);
        const int expected = lines && columns ? full.image.at<std::uint16_t>(n, c) : 0;
        wrong += part.image.at<std::uint16_t>(n, c) != expected;
        read += lines && columns;
      }
    EXPECT_EQ(wrong, 0);
    bool noted = false;
    for (const std::string& note : part.notes)
      noted |= note.find("read only the wanted pixels' chunks: " + std::to_string(read) + " of 262144") == 0;
    EXPECT_TRUE(noted) << ::testing::PrintToString(part.notes);
  }
  // Only fill values: read whole, an error naming the variable; read for the wanted pixels, an image of 0 (the
  // pipeline finds no limb in it, and the caller reads the file whole, which then says what is wrong).
  Grid fill;
  const cv::Mat fill_values(fill.rows, fill.columns, CV_16UC1, cv::Scalar(1023));
  fill.pixels = &fill_values;
  fill.value_1_1 = 1023;
  const auto all_fill = WriteAbiFile("all_fill", fill);
  EXPECT_THROW(ReadImageInput({all_fill}), InputError);
  const ImageInput zeros = ReadImageInput({all_fill}, wanted);
  EXPECT_TRUE(zeros.wanted_only);
  EXPECT_EQ(cv::countNonZero(zeros.image), 0);
}

// End to end (issue 11): an ABI-like full disk on a quarter of the 2 km grid
// (1356 x 1356, in 113 x 113 chunks), rendered by the simulator in the file's
// own navigation. Read for the disk pipeline's limb band alone
// (PipelineWantedPixels), the file gives the pipeline the same result, to the
// last bit, as read whole, from a minority of its pixels.
TEST(GoesNetcdf, TheLimbBandsChunksAloneGiveTheSameCorrections) {
  Grid g = test::QuarterFullDiskGrid();
  cv::Mat pixels;
  const auto path = test::WriteSimulatedAbiDisk("band", &g, &pixels);
  ReadOptions band;
  band.wanted = [](const ImageMetadata& m) { return PipelineWantedPixels(m, {}); };
  const ImageInput whole = ReadImageInput({path}), part = ReadImageInput({path}, band);
  ASSERT_TRUE(part.wanted_only);
  const long long read = cv::countNonZero(part.image);
  EXPECT_LT(read, static_cast<long long>(part.image.total()) / 2);
  const DiskReport a = RunDiskPipeline(whole.image, *whole.metadata), b = RunDiskPipeline(part.image, *part.metadata);
  test::ExpectSameAsWholeImage(a, b);
  EXPECT_GT(b.counts.at(PointFlag::kKept), 1000);
  std::printf("[ band read ] %lld of %zu pixels non-zero; %lld points kept\n", read, part.image.total(),
              b.counts.at(PointFlag::kKept));
}

TEST(GoesNetcdf, FloatAttributesAsInRealFilesStayWithinTheirStoragePrecision) {
  Grid g;
  g.attribute_type = NC_FLOAT;
  const ImageMetadata m = *ReadImageInput({WriteAbiFile("float", g)}).metadata;
  const auto p = m.Geometry().PixelFromGeodetic({RadFromDeg(-84.690932), RadFromDeg(33.846162), 0.0});
  // float32 keeps 24 bits (relative 6e-8): the offset (0.11 rad at most) is off by up to 7e-9 rad and
  // 241 steps of the scale by 241 x 5.6e-5 x 6e-8 = 8e-10 rad; with the PUG's rounding, under 1e-3 px.
  EXPECT_NEAR(p.pixel.x(), 234.0, 1e-3);
  EXPECT_NEAR(p.pixel.y(), 241.0, 1e-3);
}

TEST(GoesNetcdf, AFileWithoutTheProjectionVariableIsAClearError) {
  Grid g;
  g.with_projection = false;
  const auto path = WriteAbiFile("noproj", g);
  try {
    ReadImageInput({path});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("goes_imager_projection"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

// CDF-5 (classic, 64-bit data) has every type the ABI variables use; the
// fuzz seeds are written in it. It reads the same as netCDF-4.
TEST(GoesNetcdf, AClassicCdf5FileReadsAsTheNetcdf4One) {
  Grid g;
  g.mode = NC_64BIT_DATA;
  const ImageInput classic = ReadImageInput({WriteAbiFile("cdf5", g)});
  const ImageInput netcdf4 = ReadImageInput({WriteAbiFile("nc4", Grid{})});
  EXPECT_EQ(cv::norm(classic.image, netcdf4.image, cv::NORM_INF), 0.0);
  const auto p = classic.metadata->Geometry().PixelFromGeodetic({RadFromDeg(-84.690932), RadFromDeg(33.846162), 0.0});
  EXPECT_NEAR(p.pixel.x(), 234.0, 1e-3);
  EXPECT_NEAR(p.pixel.y(), 241.0, 1e-3);
}

// Issue 39, W1: a classic or CDF-5 file cut in half read with exit 0, libnetcdf
// giving zeros past the end (80 deg of limb instead of 360). Its variables'
// values no longer fit in the file: an error naming the file and both sizes.
TEST(GoesNetcdf, AClassicFileCutShortIsAClearError) {
  for (const int mode : {NC_64BIT_DATA, 0}) {
    Grid g;
    g.mode = mode;  // CDF-5, and the classic format (mode 0)
    const auto path = WriteAbiFile(mode == 0 ? "classic_cut" : "cdf5_cut", g);
    const auto whole = std::filesystem::file_size(path);
    EXPECT_NO_THROW(ReadImageInput({path}));
    std::filesystem::resize_file(path, whole / 2);
    try {
      ReadImageInput({path});
      ADD_FAILURE() << "a file cut to half its " << whole << " bytes was read";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path.string()), std::string::npos) << m;
      EXPECT_NE(m.find("cut short"), std::string::npos) << m;
      EXPECT_NE(m.find(std::to_string(whole / 2) + " bytes"), std::string::npos) << m;
    }
  }
}

// A grid step or an angle no fixed grid has (the Earth spans +-0.152 rad)
// is an error naming the variable and the range, not a sensor with
// infinite CFAC.
TEST(GoesNetcdf, AScanAngleAxisOutsideAnyFixedGridIsAClearError) {
  Grid g;
  g.x_offset = 3.0;  // rad
  const auto path = WriteAbiFile("offgrid", g);
  try {
    ReadImageInput({path});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("variable 'x'"), std::string::npos) << what;
    EXPECT_NE(what.find("within +-0.5 rad"), std::string::npos) << what;
  }
}

// Found by the netCDF harness: a CDF-5 header whose name length asks for
// 550 TB. libnetcdf 4.9.0 tries to allocate it before reading the name; the
// allocation fails, libnetcdf says so, and limbus gives the file and the reason.
// The same for a variable whose header claims 2^32 dimensions (libnetcdf's
// new_x_NC_var asks for 16 GB and then finds the file too short).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LIMBUS_TEST_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define LIMBUS_TEST_UNDER_ASAN 1
#endif
TEST(GoesNetcdf, AHeaderAskingForAnImpossibleAllocationIsAClearError) {
#ifdef LIMBUS_TEST_UNDER_ASAN
  // ASan's allocator aborts on the 550 TB request and backs the 16 GB one with
  // shadow memory: its behaviour, not production's, which this test is about.
  GTEST_SKIP() << "libnetcdf's oversized allocations are tested without AddressSanitizer";
#endif
  for (const char* name : {"regression-huge-name.cdf5", "regression-huge-var-dims.cdf5"}) {
    const auto path = test::SourceDir() / "tests/fuzz/corpus/netcdf" / name;
    try {
      ReadImageInput({path});
      ADD_FAILURE() << "no error for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cannot open as netCDF"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  }
}

// Found by the netCDF harness: a variable t of 2e37 s overflowed the
// conversion to whole seconds (UBSan). t must be a time of this century.
TEST(GoesNetcdf, ATimeOutOfRangeIsAnErrorNamingTheVariable) {
  const auto path = test::SourceDir() / "tests/fuzz/corpus/netcdf/regression-time-overflow.cdf5";
  try {
    ReadImageInput({path});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("variable 't'"), std::string::npos) << e.what();
  }
  // Issue 39, U3: t = NaN said "no variable 't'": it is there, and not a time.
  Grid g;
  g.t_j2000 = std::nan("");
  try {
    ReadImageInput({WriteAbiFile("t_nan", g)});
    ADD_FAILURE() << "t = NaN was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("variable 't' is nan: expected seconds since 2000-01-01T12:00:00Z"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace limbus
