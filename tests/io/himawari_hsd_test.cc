// The Himawari Standard Data reader on segment files written from JMA's guide
// (tests/io/hsd_test_file.h): values, navigation against PROJ's +proj=geos
// with the files' own parameters (the CGMS 4.4.4 pixel numbering: columns and
// lines from 1, line = block 7's first line + row), both byte orders, bzip2,
// a subset of segments in any order, and the errors that name file and field.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <bzlib.h>
#include <gtest/gtest.h>
#include <proj.h>

#include "io/hsd_test_file.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/io/image_input.h"

namespace limbus {
namespace {

namespace fs = std::filesystem;

// PROJ's geos for the files' own navigation: the geodetic position of a scan angle pair (rad, y south).
class HsdProj {
 public:
  explicit HsdProj(const test::HsdSpec& s) : h_m_((s.distance_km - s.req_km) * 1000.0) {
    ctx_ = proj_context_create();
    char def[256];
    std::snprintf(def, sizeof def, "+proj=geos +lon_0=%.10f +h=%.3f +a=%.4f +b=%.4f +sweep=y", s.sub_lon_deg, h_m_,
                  s.req_km * 1000.0, s.rpol_km * 1000.0);
    pj_ = proj_create(ctx_, def);
  }
  ~HsdProj() {
    proj_destroy(pj_);
    proj_context_destroy(ctx_);
  }
  std::optional<Eigen::Vector2d> LonLatDeg(double x_rad, double y_south_rad) const {
    proj_errno_reset(pj_);
    const PJ_COORD c = proj_trans(pj_, PJ_INV, proj_coord(x_rad * h_m_, -y_south_rad * h_m_, 0, 0));
    if (proj_errno(pj_) != 0 || !std::isfinite(c.lp.lam) || c.lp.lam == HUGE_VAL) return std::nullopt;
    return Eigen::Vector2d(c.lp.lam * 180.0 / kPi, c.lp.phi * 180.0 / kPi);
  }

 private:
  double h_m_;
  PJ_CONTEXT* ctx_ = nullptr;
  PJ* pj_ = nullptr;
};

// CGMS 4.4.4: column c = COFF + x 2^-16 CFAC, line l = LOFF + y 2^-16 LFAC, x and y in degrees, c and l from 1.
Eigen::Vector2d ScanRad(const test::HsdSpec& s, double c, double l) {
  return {(c - static_cast<double>(s.coff)) * 65536.0 / s.cfac * kPi / 180.0,
          (l - static_cast<double>(s.loff)) * 65536.0 / s.lfac * kPi / 180.0};
}

// An infrared disk: the warm Earth (count 1000) on cold space (4000), outside-scan beyond the frame's circle.
std::uint16_t DiskCount(const test::HsdSpec& s, const HsdProj& proj, int column, int line) {
  const Eigen::Vector2d xy = ScanRad(s, column + 1, line + 1);
  if (xy.norm() > 0.16) return s.outside_count;
  return proj.LonLatDeg(xy.x(), xy.y()) ? static_cast<std::uint16_t>(1000 + (column % 7)) : std::uint16_t{4000};
}

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void ExpectReadsAsTheGuideSays(const test::HsdSpec& s, const std::vector<fs::path>& files, int first_segment) {
  const HsdProj proj(s);
  const ImageInput in = ReadImageInput(files);
  EXPECT_EQ(in.container, ImageFormat::kHimawariHsd);
  EXPECT_EQ(in.format, "Himawari Standard Data");
  EXPECT_EQ(in.platform, "Himawari-8");
  EXPECT_EQ(in.instrument, "AHI");
  EXPECT_EQ(in.channel, "B11");
  ASSERT_TRUE(in.slot_utc);
  EXPECT_EQ(in.slot_utc->ToIso8601(), "2020-09-20T11:10:00Z");
  ASSERT_TRUE(in.metadata);
  const ImageMetadata& m = *in.metadata;
  ASSERT_EQ(m.width_px, s.columns);
  ASSERT_EQ(m.height_px, static_cast<int>(files.size()) * s.lines_per_segment);
  EXPECT_EQ(m.band, Band::kInfrared);
  const ImagingGeometry g = m.Geometry();
  const int first_line = (first_segment - 1) * s.lines_per_segment + 1;
  int compared = 0;
  for (int n = 0; n < m.height_px; n += 7)
    for (int c = 0; c < m.width_px; c += 13) {
      const std::uint16_t count = DiskCount(s, proj, c, first_line - 1 + n);
      const int want = count == s.outside_count ? 0 : 4095 - count;  // (2^12 - 1) - count: gain < 0
      ASSERT_EQ(in.image.at<std::uint16_t>(n, c), want) << c << ", " << n;
      const auto truth = proj.LonLatDeg(ScanRad(s, c + 1, first_line + n).x(), ScanRad(s, c + 1, first_line + n).y());
      const auto got = g.GeodeticFromPixel({c, n});
      ASSERT_EQ(truth.has_value(), got.has_value()) << c << ", " << n;
      if (!truth) continue;
      // 1e-7 deg is 1 cm: the float COFF/LOFF and the two implementations' rounding.
      EXPECT_NEAR(DegFromRad(got->lon_rad), truth->x(), 1e-7) << c << ", " << n;
      EXPECT_NEAR(DegFromRad(got->lat_rad), truth->y(), 1e-7) << c << ", " << n;
      ++compared;
    }
  EXPECT_GT(compared, 100);
}

TEST(HimawariHsd, TwoSouthernSegmentsInEitherOrderReadAsTheGuideSays) {
  const test::HsdSpec s;
  const HsdProj proj(s);
  const fs::path dir = Fresh("limbus_hsd_two");
  const auto count = [&](int c, int l) { return DiskCount(s, proj, c, l); };
  const fs::path nine = test::WriteHsdSegment(dir, s, 9, count), ten = test::WriteHsdSegment(dir, s, 10, count);
  ExpectReadsAsTheGuideSays(s, {ten, nine}, 9);
}

TEST(HimawariHsd, BigEndianAndBzip2FilesReadTheSame) {
  test::HsdSpec s;
  s.big_endian = true;
  const HsdProj proj(s);
  const fs::path dir = Fresh("limbus_hsd_big");
  const fs::path five = test::WriteHsdSegment(dir, s, 5, [&](int c, int l) { return DiskCount(s, proj, c, l); });
  // bzip2 it as JMA's archives do.
  std::ifstream in(five, std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), {});
  std::vector<char> packed(raw.size() + raw.size() / 100 + 600);
  unsigned packed_size = static_cast<unsigned>(packed.size());
  ASSERT_EQ(
      BZ2_bzBuffToBuffCompress(packed.data(), &packed_size, raw.data(), static_cast<unsigned>(raw.size()), 9, 0, 0),
      BZ_OK);
  const fs::path bz = fs::path(five.string() + ".bz2");
  std::ofstream(bz, std::ios::binary).write(packed.data(), packed_size);
  fs::remove(five);
  EXPECT_EQ(DetectImageFormat(bz), ImageFormat::kHimawariHsd);
  ExpectReadsAsTheGuideSays(s, {bz}, 5);
}

std::string ErrorOf(const std::vector<fs::path>& files) {
  try {
    ReadImageInput(files);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(HimawariHsd, AGapACutFileAndAnotherBandAreNamed) {
  test::HsdSpec s;
  const fs::path dir = Fresh("limbus_hsd_bad");
  const auto flat = [](int, int) { return std::uint16_t{2000}; };
  const fs::path one = test::WriteHsdSegment(dir, s, 1, flat), three = test::WriteHsdSegment(dir, s, 3, flat);
  const std::string gap = ErrorOf({one, three});
  EXPECT_NE(gap.find("a segment between them is missing"), std::string::npos) << gap;
  EXPECT_NE(gap.find(three.string() + ": header block 7: first line 221"), std::string::npos) << gap;
  test::HsdSpec other = s;
  other.band = 13;
  const fs::path b13 = test::WriteHsdSegment(dir, other, 2, flat);
  EXPECT_NE(ErrorOf({one, b13}).find("mixed images in one call"), std::string::npos);
  // --channel picks a band's segments among several bands'; a band not there is named with those that are.
  ReadOptions b11;
  b11.channel = "B11";
  const ImageInput picked = ReadImageInput({b13, one}, b11);
  EXPECT_EQ(picked.channel, "B11");
  EXPECT_EQ(picked.image.rows, s.lines_per_segment);
  ReadOptions b07;
  b07.channel = "B07";
  try {
    ReadImageInput({b13, one}, b07);
    ADD_FAILURE() << "no error for a band that is not there";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no segment of that band among the files (they hold B13, B11)"),
              std::string::npos)
        << e.what();
  }
  // Cut in the data: the header says how long it is.
  const auto size = fs::file_size(one);
  fs::resize_file(one, size - 1000);
  const std::string cut = ErrorOf({one});
  EXPECT_NE(cut.find(one.string() + ": the file is"), std::string::npos) << cut;
  EXPECT_NE(cut.find("(truncated)"), std::string::npos) << cut;
  // Cut in the header blocks.
  fs::resize_file(one, 600);  // blocks 1-4 take 282 + 50 + 127 + 139 = 598 bytes
  const std::string head = ErrorOf({one});
  EXPECT_NE(head.find(one.string() + ": header block 5"), std::string::npos) << head;
}

}  // namespace
}  // namespace limbus
