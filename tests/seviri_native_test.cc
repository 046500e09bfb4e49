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
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/geometry/sensor_model.h"
#include "limbus/io/image_input.h"
#include "test_util.h"

namespace limbus {
namespace {

std::filesystem::path Real(const std::string& name) { return test::SourceDir() / "tests/data/realdata" / name; }
const std::string kMsg4 = "H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__";
const std::string kMsg5 = "H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__";
const std::string kMsgPro = "H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__";

std::vector<unsigned char> Bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void Put(std::vector<unsigned char>* b, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) b->push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xff));
}

// One 80-byte ASCII record: name and ": " in 30 bytes, the value in 50.
void Record(std::vector<unsigned char>* b, const std::string& name, const std::string& value) {
  std::string r = name;
  r.resize(28, ' ');
  r += ": " + value;
  r.resize(79, ' ');
  r += '\n';
  b->insert(b->end(), r.begin(), r.end());
}

struct NativeFile {
  std::string bands = "--------X---";  // IR_108 only
  int south = 1393, east = 1;
  int corrupt_line_channel = -1;  // a line whose record names channel 1 instead
  std::size_t truncate_to = 0;
};

// Counts pattern for a channel other than IR_108: its own value per line.
std::uint16_t OtherCount(int row, int col) { return static_cast<std::uint16_t>((row * 7 + col) % 1024); }

std::filesystem::path WriteNative(const std::string& name, const NativeFile& f, const cv::Mat& ir108) {
  std::vector<unsigned char> b;
  Record(&b, "FormatName", "NATIVE");
  b.resize(3674, ' ');  // the rest of the main product header is not read
  const int lines = ir108.rows, columns = ir108.cols;
  const std::pair<const char*, std::string> secondary[] = {
      {"ABID", ""},
      {"SMOD", ""},
      {"APXS", ""},
      {"AVPA", ""},
      {"LSCD", ""},
      {"LMAP", ""},
      {"QDLC", ""},
      {"QDLP", ""},
      {"QQAI", ""},
      {"SelectedBandIDs", f.bands},
      {"SouthLineSelectedRectangle", std::to_string(f.south)},
      {"NorthLineSelectedRectangle", std::to_string(f.south + lines - 1)},
      {"EastColumnSelectedRectangle", std::to_string(f.east)},
      {"WestColumnSelectedRectangle", std::to_string(f.east + columns - 1)},
      {"NumberLinesVISIR", std::to_string(lines)},
      {"NumberColumnsVISIR", std::to_string(columns)},
      {"NumberLinesHRV", "0"},
      {"NumberColumnsHRV", "0"}};
  for (const auto& [n, v] : secondary) Record(&b, n, v);
  b.resize(b.size() + 38, 0);  // GP_PK_HEADER, GP_PK_SH1
  b.push_back(1);              // 15HeaderVersion
  const auto pro = Bytes(Real(kMsgPro));
  const std::size_t header_length =
      (std::size_t{pro[4]} << 24) | (std::size_t{pro[5]} << 16) | (std::size_t{pro[6]} << 8) | std::size_t{pro[7]};
  b.insert(b.end(), pro.begin() + static_cast<std::ptrdiff_t>(header_length), pro.end());
  b.resize(b.size() + 19786, 0);  // IMPFConfiguration
  for (int r = 0; r < lines; ++r) {
    for (int ch = 1; ch <= 11; ++ch) {
      if (f.bands[static_cast<std::size_t>(ch - 1)] != 'X') continue;
      b.resize(b.size() + 38, 0);
      b.push_back(1);
      Put(&b, 322, 2);
      b.resize(b.size() + 10, 0);
      Put(&b, static_cast<std::uint64_t>(f.south + r), 4);
      b.push_back(static_cast<unsigned char>(r == f.corrupt_line_channel ? 1 : ch));
      Put(&b, 19276, 2);                                           // 2010-10-11
      Put(&b, static_cast<std::uint64_t>(50400000 + r * 300), 4);  // 14:00:00 + 0.3 s per line
      b.insert(b.end(), {1, 1, 1});
      std::uint64_t acc = 0;
      int bits = 0;
      for (int c = 0; c < columns; ++c) {
        const std::uint16_t v = ch == 9 ? ir108.at<std::uint16_t>(r, c) : OtherCount(r, c);
        acc = (acc << 10) | v;
        bits += 10;
        while (bits >= 8) b.push_back(static_cast<unsigned char>((acc >> (bits -= 8)) & 0xff));
      }
    }
  }
  if (f.truncate_to > 0) b.resize(f.truncate_to);
  const auto path = std::filesystem::temp_directory_path() / ("limbus_native_test_" + name);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return path;
}

const ImageInput& Hrit() {
  static const ImageInput in = ReadImageInput({Real(kMsg4), Real(kMsg5)});
  return in;
}

TEST(SeviriNative, ReadsAndNavigatesTheImageAsTheHritSegmentsOfIt) {
  const ImageInput hrit = Hrit();
  const auto path = WriteNative("ir108.nat", {}, hrit.image);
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
}

TEST(SeviriNative, ACropOfTheGridKeepsItsPlaceAndTheChannelIsChosen) {
  // Two channels, the rectangle's east column 1001 and south line 1493: pixel (0, 0) is
  // full-disk column 1001, line 1493, so the sub-satellite point is at column 1855 - 1000 + 0.5.
  const cv::Mat ir = Hrit().image(cv::Rect(1000, 100, 1000, 300)).clone();
  NativeFile f;
  f.bands = "----X---X---";  // WV_062 and IR_108
  f.south = 1393 + 100;
  f.east = 1001;
  const auto path = WriteNative("two_channels.nat", f, ir);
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
  const auto good = WriteNative("small.nat", {}, ir);
  ReadOptions vis;
  vis.channel = "VIS006";
  ExpectError(good, vis, "SelectedBandIDs --------X---");
  ReadOptions hrv;
  hrv.channel = "HRV";
  ExpectError(good, hrv, "not HRV");
  NativeFile bad;
  bad.corrupt_line_channel = 5;
  ExpectError(WriteNative("corrupt.nat", bad, ir), {}, "holds channel 1, line 1398");
  NativeFile cut;
  cut.truncate_to = 450400 + 10 * (65 + 4640);
  ExpectError(WriteNative("cut.nat", cut, ir), {}, "truncated");
}

}  // namespace
}  // namespace limbus
