// The SEVIRI native reader. No native file is among the real test files
// (tests/data/realdata/README.md), so the tests build one from the real HRIT
// files of the same image: the Meteosat-9 prologue becomes the native
// 15_DATA_HEADER (a version byte before it, IMPFConfiguration after it) and
// the IR_108 counts of segments 4 and 5 the line records of full-disk lines
// 1393-2320, in the layout of the MSG Level 1.5 Native Format File
// Definition as satpy's seviri_l1b_native reads it. What this shows: the
// native reader navigates and reads that image exactly as the HRIT reader
// does, it finds the channel among several, and it refuses a file whose
// records are not where its header says. What it cannot show: that a real
// .nat file has this layout; the reader checks every line record's channel
// and line number so that a real file laid out otherwise is an error, not a
// wrong image.
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "band_read_checks.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/geometry/sensor_model.h"
#include "limbus/io/image_input.h"
#include "seviri_native_file.h"
#include "test_util.h"

namespace limbus {
namespace {

using test::kMsg4;
using test::kMsg5;
using test::RealFile;

using test::NativeFile;
using test::OtherCount;

std::filesystem::path WriteTempNative(const std::string& name, const NativeFile& f, const cv::Mat& ir108) {
  const auto path = std::filesystem::temp_directory_path() / ("limbus_native_test_" + name);
  test::WriteNative(path, f, ir108);
  return path;
}

const ImageInput& Hrit() {
  static const ImageInput in = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5)});
  return in;
}

TEST(SeviriNative, ReadsAndNavigatesTheImageAsTheHritSegmentsOfIt) {
  const ImageInput hrit = Hrit();
  const auto path = WriteTempNative("ir108.nat", {}, hrit.image);
  EXPECT_EQ(DetectImageFormat(path), ImageFormat::kSeviriNative);
  const ImageInput nat = ReadImageInput({path});
  EXPECT_EQ(nat.format, "SEVIRI native");
  ASSERT_EQ(nat.image.size(), hrit.image.size());
  EXPECT_EQ(cv::norm(nat.image, hrit.image, cv::NORM_INF), 0.0);
  ASSERT_TRUE(nat.metadata);
  EXPECT_EQ(nat.metadata->band, Band::kInfrared);
  EXPECT_EQ(nat.metadata->body.equatorial_radius_m(), hrit.metadata->body.equatorial_radius_m());
  // The native grid step (3.0004032 km over 35785.831 km) is CFAC 13642337 to 1e-7:
  // under 1e-3 px anywhere on the disk, 1856 px from its centre.
  const ImagingGeometry gn = nat.metadata->Geometry(), gh = hrit.metadata->Geometry();
  for (const auto& [lon, lat] : {std::pair{0.0, 0.0}, {60.0, -10.0}, {-70.0, 5.0}, {10.0, 14.0}}) {
    const Geodetic p{RadFromDeg(lon), RadFromDeg(lat), 0.0};
    EXPECT_NEAR((gn.PixelFromGeodetic(p).pixel - gh.PixelFromGeodetic(p).pixel).norm(), 0.0, 1e-3)
        << lon << ", " << lat;
  }
  bool half_pixel_noted = false;
  for (const auto& n : nat.notes) half_pixel_noted |= n.find("TypeOfEarthModel 1") != std::string::npos;
  EXPECT_TRUE(half_pixel_noted);
  // Line times 14:00:00 + 0.3 s per line: mid-scan at line 463.5.
  EXPECT_NEAR(nat.metadata->utc.UnixSeconds() - (1286805600.0 + 0.3 * 463.5), 0.0, 1e-3);
  // The slot: the prologue's repeat cycle start to the minute, 2010-10-11 14:00 as the HRIT names say.
  ASSERT_TRUE(nat.slot_utc);
  EXPECT_EQ(nat.slot_utc->UnixSeconds(), 1286805600.0);
  EXPECT_EQ(nat.instrument, "SEVIRI");
}

TEST(SeviriNative, ACropOfTheGridKeepsItsPlaceAndTheChannelIsChosen) {
  // Two channels, the rectangle's east column 1001 and south line 1493: pixel (0, 0) is
  // full-disk column 1001, line 1493, so the sub-satellite point is at column 1855 - 1000 + 0.5.
  const cv::Mat ir = Hrit().image(cv::Rect(1000, 100, 1000, 300)).clone();
  NativeFile f;
  f.bands = "----X---X---";  // WV_062 and IR_108
  f.south = 1393 + 100;
  f.east = 1001;
  const auto path = WriteTempNative("two_channels.nat", f, ir);
  const ImageInput nat = ReadImageInput({path});
  EXPECT_EQ(cv::norm(nat.image, ir, cv::NORM_INF), 0.0);
  const auto ssp = nat.metadata->Geometry().PixelFromGeodetic({0.0, 0.0, 0.0}).pixel;
  EXPECT_NEAR(ssp.x(), 1855.0 - 1000.0 + 0.5, 1e-6);
  EXPECT_NEAR(ssp.y(), 1855.0 - 1492.0 + 0.5, 1e-6);
  ReadOptions wv;
  wv.channel = "WV_062";
  const ImageInput w = ReadImageInput({path}, wv);
  EXPECT_EQ(w.image.at<std::uint16_t>(7, 11), OtherCount(7, 11));
  EXPECT_EQ(w.metadata->band, Band::kInfrared);
}

TEST(SeviriNative, OnlyTheWantedSpansAreUnpacked) {
  // Spans that start and end anywhere in a group of four 10-bit pixels (five
  // bytes), one or two a line, some lines none: exactly those pixels, the rest 0.
  const ImageInput hrit = Hrit();
  const auto path = WriteTempNative("spans.nat", {}, hrit.image);
  ReadOptions o;
  o.wanted = [](const ImageMetadata& m) {
    std::vector<LineSpans> lines(static_cast<std::size_t>(m.height_px));
    for (int n = 0; n < m.height_px; ++n) {
      LineSpans& l = lines[static_cast<std::size_t>(n)];
      if (n % 5 == 4) continue;
      l.spans[0] = {n % 7, n % 7 + 13 + n % 3};
      l.spans[1] = {1001 + n % 4, 3700 + n % 12};
      l.count = n % 2 ? 2 : 1;
    }
    return std::optional(lines);
  };
  const ImageInput part = ReadImageInput({path}, o);
  ASSERT_TRUE(part.wanted_only);
  const auto lines = *o.wanted(*part.metadata);
  cv::Mat expected = cv::Mat::zeros(hrit.image.size(), hrit.image.type());
  for (int n = 0; n < expected.rows; ++n)
    for (int k = 0; k < lines[static_cast<std::size_t>(n)].count; ++k) {
      const auto [begin, end] = lines[static_cast<std::size_t>(n)].spans[static_cast<std::size_t>(k)];
      hrit.image.row(n).colRange(begin, end).copyTo(expected.row(n).colRange(begin, end));
    }
  EXPECT_EQ(cv::norm(part.image, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(expected), 500000);  // the spans hold pixels of the disk, not only 0
  bool noted = false;
  for (const auto& n : part.notes) noted |= n.find("unpacked only the wanted pixels") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SeviriNative, ReusedBuffersGiveTheImagesOfFreshReads) {
  // One ReadBuffers for a sequence of reads, as a batch worker uses it: each
  // image equals a read without buffers to the last pixel (the spans read,
  // and 0 everywhere else), whatever the read before it wrote; the memory is
  // reused only once nothing else holds the last image.
  const auto path = WriteTempNative("buffers.nat", {}, Hrit().image);
  auto spans_from = [](int first_column) {
    return [first_column](const ImageMetadata& m) {
      std::vector<LineSpans> lines(static_cast<std::size_t>(m.height_px));
      for (int n = 0; n < m.height_px; ++n) {
        LineSpans& l = lines[static_cast<std::size_t>(n)];
        l.spans[0] = {first_column + n % 9, first_column + 200 + n % 5};
        l.spans[1] = {3000 - first_column, 3400 - first_column + n % 3};
        l.count = n % 3 ? 2 : 1;
      }
      return std::optional(lines);
    };
  };
  ReadOptions band_a, band_b, whole;
  band_a.wanted = spans_from(100), band_b.wanted = spans_from(700);
  ReadBuffers buffers;
  for (ReadOptions* o : {&band_a, &band_b, &whole}) o->buffers = &buffers;
  auto fresh = [&](ReadOptions o) {
    o.buffers = nullptr;
    return ReadImageInput({path}, o).image;
  };
  auto same = [](const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF) == 0.0; };

  cv::Mat a = ReadImageInput({path}, band_a).image;
  const cv::Mat a_copy = a.clone();
  EXPECT_TRUE(same(a, fresh(band_a)));
  // `a` is still held: the next read must not write into it.
  cv::Mat b = ReadImageInput({path}, band_b).image;
  EXPECT_NE(b.data, a.data);
  EXPECT_TRUE(same(a, a_copy));
  EXPECT_TRUE(same(b, fresh(band_b)));
  // Let go: the next reads reuse the memory. A band after another band (the
  // first one's pixels outside the second are 0 again), the whole image after
  // a band, a band after the whole image.
  const unsigned char* memory = b.data;
  a.release(), b.release();
  for (ReadOptions* o : {&band_a, &whole, &band_b}) {
    cv::Mat next = ReadImageInput({path}, *o).image;
    EXPECT_EQ(next.data, memory);
    EXPECT_TRUE(same(next, fresh(*o)));
  }
}

TEST(SeviriNative, TheLimbBandAloneGivesTheSameCorrections) {
  // The real Meteosat-9 lines as a native file: the pipeline on the limb
  // band's pixels alone (PipelineWantedPixels) and on the whole image.
  const auto path = WriteTempNative("band.nat", {}, Hrit().image);
  ReadOptions band;
  band.wanted = [](const ImageMetadata& m) { return PipelineWantedPixels(m, {}); };
  const ImageInput whole = ReadImageInput({path}), part = ReadImageInput({path}, band);
  ASSERT_TRUE(part.wanted_only);
  EXPECT_LT(cv::countNonZero(part.image), static_cast<int>(part.image.total() / 2));
  const DiskReport a = RunDiskPipeline(whole.image, *whole.metadata), b = RunDiskPipeline(part.image, *part.metadata);
  test::ExpectSameAsWholeImage(a, b);
  EXPECT_GT(b.counts.at(PointFlag::kKept), 1000);
}

void ExpectError(const std::filesystem::path& path, const ReadOptions& o, const std::string& needle) {
  try {
    ReadImageInput({path}, o);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(SeviriNative, AMissingChannelHrvARecordOutOfPlaceAndATruncatedFileAreErrors) {
  const cv::Mat ir = Hrit().image(cv::Rect(0, 0, 3712, 20)).clone();
  const auto good = WriteTempNative("small.nat", {}, ir);
  ReadOptions vis;
  vis.channel = "VIS006";
  ExpectError(good, vis, "SelectedBandIDs --------X---");
  ReadOptions hrv;
  hrv.channel = "HRV";
  ExpectError(good, hrv, "not HRV");
  NativeFile bad;
  bad.corrupt_line_channel = 5;
  ExpectError(WriteTempNative("corrupt.nat", bad, ir), {}, "holds channel 1, line 1398");
  NativeFile cut;
  cut.truncate_to = 450400 + 10 * (65 + 4640);
  ExpectError(WriteTempNative("cut.nat", cut, ir), {}, "truncated");
  // Issue 39, U4: "1393abc" read as 1393 (then a mismatch of lines); now the field and its text are named.
  NativeFile text;
  text.south_text = "1393abc";
  ExpectError(WriteTempNative("text.nat", text, ir), {}, "SouthLineSelectedRectangle is \"1393abc\": expected");
}

}  // namespace
}  // namespace limbus

namespace limbus {
namespace {

// Issue 39, W10 and W4: blank line records read as zeros with no word, and
// line times on day 65535 (2137) or spread over weeks read with exit 0.
TEST(SeviriNative, BlankLinesAreNotedAndImpossibleLineTimesRefused) {
  const ImageInput& hrit = Hrit();
  NativeFile blank;
  blank.blank_lines = 200;
  const ImageInput part = ReadImageInput({WriteTempNative("blank200.nat", blank, hrit.image)});
  bool noted = false;
  for (const std::string& n : part.notes) noted |= n.find("200 of 928 lines of IR_108 are blank records") == 0;
  EXPECT_TRUE(noted);
  EXPECT_EQ(cv::countNonZero(part.image.rowRange(0, 200)), 0);
  EXPECT_GT(cv::countNonZero(part.image.rowRange(200, 928)), 0);
  const auto expect_refused = [&](const NativeFile& f, const std::string& name, const std::string& says) {
    const auto path = WriteTempNative(name, f, hrit.image);
    try {
      ReadImageInput({path});
      ADD_FAILURE() << name << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  NativeFile all = blank;
  all.blank_lines = 928;
  expect_refused(all, "blank_all.nat", "is blank: no line of the image is in the file");
  NativeFile late;
  late.last_line_day = 19276 + 20;  // the last line three weeks after the others
  expect_refused(late, "late_line.nat", "the line times span 480 h");
  NativeFile future;
  future.last_line_day = 65535;  // 2137
  expect_refused(future, "day65535.nat", "is after 2100-01-01");
}

}  // namespace
}  // namespace limbus
