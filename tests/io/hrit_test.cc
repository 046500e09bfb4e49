// The HRIT reader on the real files of tests/data/realdata (provenance in its
// README): decoded headers against ../shared/realdata/README.md's table, the
// stacking of segments, the pixels against an independent decode, the
// navigation against the CGMS 03 formulas, and every bad file an InputError.
#include "limbus/io/hrit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <bzlib.h>
#include <gtest/gtest.h>

#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "limbus/io/metadata.h"
#include "test_util.h"

namespace limbus {
namespace {

using test::kB11;
using test::kMsg4;
using test::kMsg5;
using test::kMsgPro;
using test::RealFile;
const std::string kMsg3 = "H-000-MSG3__-MSG3________-WV_073___-000008___-201311271015-C_";

double UnixOf(int year, int month, int day, int h, int m, double s) {
  char date[32];
  std::snprintf(date, sizeof date, "%04d-%02d-%02dT00:00:00Z", year, month, day);
  return static_cast<double>(UtcTime::Parse(date).unix_seconds) + h * 3600.0 + m * 60.0 + s;
}

struct Expected {
  std::string file, agency;
  int bits, columns, lines, compression;
  std::string projection;
  int cfac, lfac, coff, loff, segment, segment_first, segment_last, first_line, spacecraft, channel;
};

// ../shared/realdata/README.md, "Decoded headers" (first_line: JMA's record 128; 0 for EUMETSAT).
const Expected kTable[] = {
    {"IMG_DK01B05_202009201110_010.hrit.bz2", "JMA", 16, 2750, 275, 0, "GEOS(140.70)", 10233137, 10233137, 1375, 1375,
     10, 1, 10, 2476, 0, 0},
    {"IMG_DK01B06_202009201110_010.hrit.bz2", "JMA", 16, 2750, 275, 0, "GEOS(140.70)", 10233137, 10233137, 1375, 1375,
     10, 1, 10, 2476, 0, 0},
    {kB11, "JMA", 16, 2750, 275, 0, "GEOS(140.70)", 10233137, 10233137, 1375, 1375, 10, 1, 10, 2476, 0, 0},
    {kMsg4, "EUMETSAT", 10, 3712, 464, 0, "GEOS(+000.0)", -13642337, -13642337, 1856, 464, 4, 1, 8, 0, 322, 9},
    {kMsg5, "EUMETSAT", 10, 3712, 464, 0, "GEOS(+000.0)", -13642337, -13642337, 1856, 0, 5, 1, 8, 0, 322, 9},
    {kMsg3, "EUMETSAT", 10, 3712, 464, 1, "GEOS(+000.0)", -13642337, -13642337, 1856, -1392, 8, 1, 8, 0, 323, 6},
};

TEST(Hrit, DecodedHeadersEqualTheRealdataReadmeTable) {
  for (const Expected& e : kTable) {
    SCOPED_TRACE(e.file);
    const HritHeader h = ReadHritFile(RealFile(e.file)).header;
    ASSERT_TRUE(h.agency.has_value());
    EXPECT_EQ(ToString(*h.agency), e.agency);
    EXPECT_EQ(h.file_type, 0);
    EXPECT_EQ(h.bits_per_pixel, e.bits);
    EXPECT_EQ(h.columns, e.columns);
    EXPECT_EQ(h.lines, e.lines);
    EXPECT_EQ(h.compression, e.compression);
    EXPECT_EQ(h.projection, e.projection);
    EXPECT_EQ(h.cfac, e.cfac);
    EXPECT_EQ(h.lfac, e.lfac);
    EXPECT_EQ(h.coff, e.coff);
    EXPECT_EQ(h.loff, e.loff);
    EXPECT_EQ(h.segment, e.segment);
    EXPECT_EQ(h.segment_first, e.segment_first);
    EXPECT_EQ(h.segment_last, e.segment_last);
    EXPECT_EQ(h.first_line, e.first_line);
    EXPECT_EQ(h.spacecraft_id, e.spacecraft);
    EXPECT_EQ(h.channel_id, e.channel);
  }
}

TEST(Hrit, ImageTimesComeFromTheLineTimesOfTheHeaders) {
  // Himawari full-disk scans start at the nominal slot (11:10 here) and take 10 min;
  // segment 10 of 10 is the last part of the scan.
  const ImageInput him = ReadImageInput({RealFile(kB11)});
  const double t = him.metadata->utc.UnixSeconds();
  EXPECT_GT(t, UnixOf(2020, 9, 20, 11, 15, 0));
  EXPECT_LT(t, UnixOf(2020, 9, 20, 11, 20, 0));
  // SEVIRI's repeat cycle is 15 min from 14:00; record 129 of segment 4 says line 1393 was
  // taken at 14:04:57.761 (CDS day 19276, 50697761 ms, decoded with Python's struct).
  const ImageInput msg = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5)});
  const double m = msg.metadata->utc.UnixSeconds();
  EXPECT_GT(m, UnixOf(2010, 10, 11, 14, 4, 57.761));
  EXPECT_LT(m, UnixOf(2010, 10, 11, 14, 15, 0));
  // The slot each is filed under is the nominal one its names give; the platform and imager are the names' too.
  ASSERT_TRUE(him.slot_utc && msg.slot_utc);
  EXPECT_EQ(him.slot_utc->UnixSeconds(), UnixOf(2020, 9, 20, 11, 10, 0));
  EXPECT_EQ(msg.slot_utc->UnixSeconds(), UnixOf(2010, 10, 11, 14, 0, 0));
  EXPECT_EQ(him.instrument, "AHI");
  EXPECT_EQ(msg.instrument, "SEVIRI");
  EXPECT_EQ(msg.platform, "Meteosat-9 (MSG2)");  // spacecraft id 322 (the realdata README)
}

TEST(Hrit, MsgSegmentsStackTo3712x928WithTheZeroBasedLineOffsetInAnyOrder) {
  for (const auto& order : {std::vector<std::string>{kMsg4, kMsg5}, std::vector<std::string>{kMsg5, kMsg4}}) {
    const ImageInput in = ReadImageInput({RealFile(order[0]), RealFile(order[1])});
    EXPECT_EQ(in.image.cols, 3712);
    EXPECT_EQ(in.image.rows, 928);
    ASSERT_TRUE(in.metadata);
    const auto* s = dynamic_cast<const CgmsGeosSensor*>(in.metadata->sensor.get());
    ASSERT_NE(s, nullptr);
    // Segment 4's LOFF 464 and COFF 1856, 1-based, plus half a pixel for the
    // prologue (found beside the segments): TypeOfEarthModel 1.
    EXPECT_EQ(s->parameters().loff, 463.5);
    EXPECT_EQ(s->parameters().coff, 1855.5);
    EXPECT_EQ(s->parameters().sweep, Sweep::kY);
    EXPECT_EQ(in.files.front(), RealFile(kMsg4).string());  // line order: segment 4 first
    EXPECT_EQ(in.format, "EUMETSAT HRIT");
  }
}

TEST(Hrit, HimawariSegmentRowsLandAtFullDiskLines2476To2750) {
  const ImageInput in = ReadImageInput({RealFile(kB11)});
  ASSERT_EQ(in.image.rows, 275);
  const auto* s = dynamic_cast<const CgmsGeosSensor*>(in.metadata->sensor.get());
  ASSERT_NE(s, nullptr);
  // CGMS 03: y = (l - LOFF) 2^16 / LFAC degrees with l the 1-based full-disk line.
  for (const int row : {0, 137, 274}) {
    const double full_disk_line = 2476 + row;
    const double y_deg = (full_disk_line - 1375.0) * 65536.0 / 10233137.0;
    EXPECT_NEAR(s->ScanAnglesFromPixel({1374.0, row}).y(), RadFromDeg(y_deg), 1e-12) << "row " << row;
  }
}

// An independent unpacking: bit by bit, most significant first.
int BitByBit(const std::vector<unsigned char>& bytes, std::size_t offset, std::uint64_t index, int bits) {
  int v = 0;
  for (int k = 0; k < bits; ++k) {
    const std::uint64_t b = index * static_cast<std::uint64_t>(bits) + static_cast<std::uint64_t>(k);
    v = (v << 1) | ((bytes[offset + (b >> 3)] >> (7 - (b & 7))) & 1);
  }
  return v;
}

TEST(Hrit, PixelsEqualAnIndependentDecode) {
  for (const std::string& name : {kB11, kMsg4}) {
    SCOPED_TRACE(name);
    const HritFile f = ReadHritFile(RealFile(name));
    const cv::Mat counts = UnpackHritPixels(f);
    long long mismatches = 0;
    for (int r = 0; r < counts.rows; ++r)
      for (int c = 0; c < counts.cols; ++c)
        mismatches += counts.at<std::uint16_t>(r, c) !=
                      BitByBit(f.bytes, f.header.header_length,
                               static_cast<std::uint64_t>(r) * static_cast<std::uint64_t>(counts.cols) +
                                   static_cast<std::uint64_t>(c),
                               f.header.bits_per_pixel);
    EXPECT_EQ(mismatches, 0);
  }
  // Values decoded with Python (tests/data/realdata/README.md).
  const cv::Mat him = UnpackHritPixels(ReadHritFile(RealFile(kB11)));
  const int row0[10] = {657, 656, 654, 652, 651, 651, 652, 653, 653, 654};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(him.at<std::uint16_t>(0, 1370 + i), row0[i]);
  EXPECT_EQ(him.at<std::uint16_t>(274, 1375), 1023);  // space below the south limb
  const cv::Mat msg = UnpackHritPixels(ReadHritFile(RealFile(kMsg4)));
  EXPECT_EQ(cv::sum(msg.row(463))[0], 1719406.0);
  EXPECT_EQ(cv::sum(msg.row(0))[0], 1831176.0);
  EXPECT_EQ(msg.at<std::uint16_t>(463, 53), 0);
  EXPECT_EQ(msg.at<std::uint16_t>(463, 54), 246);
  EXPECT_EQ(msg.at<std::uint16_t>(231, 1856), 524);
}

TEST(Hrit, JmaInfraredIsTurnedRoundByItsDataFunctionAndVisibleIsNot) {
  // B11's table maps count 0 to 330 K and 1023 to 130 K: the disk (warm) has low counts.
  const ImageInput ir = ReadImageInput({RealFile(kB11)});
  EXPECT_EQ(ir.metadata->band, Band::kInfrared);
  EXPECT_EQ(ir.image.at<std::uint16_t>(0, 1370), 1023 - 657);
  EXPECT_EQ(ir.image.at<std::uint16_t>(274, 1375), 0);  // space is dark
  const ImageInput vis = ReadImageInput({RealFile("IMG_DK01B05_202009201110_010.hrit.bz2")});
  EXPECT_EQ(vis.metadata->band, Band::kVisible);  // B05 1.6 um: its data function says VISIBLE, ALBEDO(%)
  const cv::Mat counts = UnpackHritPixels(ReadHritFile(RealFile("IMG_DK01B05_202009201110_010.hrit.bz2")));
  EXPECT_EQ(cv::norm(counts, vis.image, cv::NORM_INF), 0.0);  // no count above 1023 in this file
}

TEST(Hrit, SeviriPrologueGivesProjectionLongitudeEarthModelAndOrbit) {
  const SeviriPrologue p = ParseSeviriPrologue(ReadHritFile(RealFile(kMsgPro)));
  EXPECT_EQ(p.satellite_id, 322);  // Meteosat-9
  EXPECT_EQ(p.projection_lon_deg, 0.0);
  EXPECT_NEAR(p.earth_equatorial_m, 6378169.0, 1e-6);  // the CGMS model, EUM/MSG/ICD/105
  EXPECT_NEAR(p.earth_polar_m, 6356583.8, 1e-6);
  EXPECT_EQ(p.earth_model_type, 1);  // processed in 2010, before EUMETSAT's December 2017 correction
  // The VIS/IR reference grid: 3712 x 3712 from the south-east corner, steps of
  // 3.0004 km (the CGMS CFAC 13642337: 2^16 / deg(step / 35785.831 km)).
  EXPECT_EQ(p.grid_lines, 3712);
  EXPECT_EQ(p.grid_columns, 3712);
  EXPECT_EQ(p.grid_origin, 2);
  EXPECT_NEAR(p.grid_column_step_km, 3.0004032, 1e-6);
  EXPECT_NEAR(p.grid_line_step_km, 3.0004032, 1e-6);
  // The orbit polynomial at 14:05:44 UTC, evaluated separately in Python:
  // lon 0.5591691 deg, lat -0.3460419 deg, 42161.876 km from the centre.
  const auto r = p.PositionEcefM(UnixOf(2010, 10, 11, 14, 5, 44));
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->norm(), 42161876.036, 1.0);
  EXPECT_NEAR(DegFromRad(std::atan2(r->y(), r->x())), 0.5591691, 1e-6);
  EXPECT_NEAR(DegFromRad(std::asin(r->z() / r->norm())), -0.3460419, 1e-6);
  // The rectified image is navigated from the nominal view; the orbit is reported, not used.
  const ImageInput in = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5), RealFile(kMsgPro)});
  ASSERT_TRUE(in.actual_satellite_ecef_m.has_value());
  EXPECT_NEAR(in.metadata->satellite.distance_m(), 42164000.0, 1e-6);
}

// CGMS 03 (LRIT/HRIT Global Specification 4.4.3.2), written out here: the
// 1-based column and line of a geodetic point, sweep y.
Eigen::Vector2d CgmsPixel(double lon_deg, double lat_deg, double sub_lon_deg, double cfac, double lfac, double coff,
                          double loff) {
  const double req = 6378.169, rpol = 6356.5838, h = 42164.0;
  const double lat = RadFromDeg(lat_deg), dlon = RadFromDeg(lon_deg - sub_lon_deg);
  const double c_lat = std::atan(rpol * rpol / (req * req) * std::tan(lat));
  const double e2 = (req * req - rpol * rpol) / (req * req);
  const double rl = rpol / std::sqrt(1.0 - e2 * std::cos(c_lat) * std::cos(c_lat));
  const double r1 = h - rl * std::cos(c_lat) * std::cos(dlon);
  const double r2 = -rl * std::cos(c_lat) * std::sin(dlon);
  const double r3 = rl * std::sin(c_lat);
  const double rn = std::sqrt(r1 * r1 + r2 * r2 + r3 * r3);
  const double x = DegFromRad(std::atan(-r2 / r1)), y = DegFromRad(std::asin(-r3 / rn));
  return {coff + x * cfac / 65536.0, loff + y * lfac / 65536.0};
}

TEST(Hrit, NavigationFromTheHeadersIsTheCgmsFormula) {
  struct Case {
    std::vector<std::string> files;
    double sub_lon, cfac, lfac, coff, loff_0based_image;  // loff: 1-based line of y = 0 minus the image's first line
  };
  // The Meteosat-9 image of 2010 has TypeOfEarthModel 1: its pixels lie 1.5 km
  // (half a pixel) north and west of the GEOS grid, so a ground point is seen
  // half a column further west (columns grow westward: CFAC < 0) and half a
  // line further north (lines grow northward: LFAC < 0) than the formula says.
  const Case cases[] = {{{kB11}, 140.7, 10233137, 10233137, 1375, 1375.0 - 2476.0 + 1.0},
                        {{kMsg4, kMsg5}, 0.0, -13642337, -13642337, 1856 + 0.5, 464.0 + 0.5}};
  const double points[][2] = {{0.0, 0.0}, {60.0, -50.0}, {-70.0, 10.0}, {20.0, -75.0}, {75.0, 5.0}};
  for (const Case& c : cases) {
    std::vector<std::filesystem::path> paths;
    for (const auto& f : c.files) paths.push_back(RealFile(f));
    const ImageMetadata m = *ReadImageInput(paths).metadata;
    const ImagingGeometry g = m.Geometry();
    for (const auto& p : points) {
      const double lon = c.sub_lon + p[0], lat = p[1];
      const PixelLookup hit = g.PixelFromGeodetic({RadFromDeg(lon), RadFromDeg(lat), 0.0});
      ASSERT_EQ(hit.visibility, Visibility::kVisible) << lon << ", " << lat;
      // 1-based CGMS pixel -> limbus's 0-based pixel of the stacked image.
      const Eigen::Vector2d cgms = CgmsPixel(lon, lat, c.sub_lon, c.cfac, c.lfac, c.coff, c.loff_0based_image);
      EXPECT_NEAR(hit.pixel.x(), cgms.x() - 1.0, 1e-6) << c.files.front() << " at " << lon << ", " << lat;
      EXPECT_NEAR(hit.pixel.y(), cgms.y() - 1.0, 1e-6) << c.files.front() << " at " << lon << ", " << lat;
    }
  }
}

// --- bad files ------------------------------------------------------------

std::vector<unsigned char> Bytes(const std::string& name) {
  std::ifstream in(RealFile(name), std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::filesystem::path Write(const std::string& name, const std::vector<unsigned char>& bytes) {
  const auto path = std::filesystem::temp_directory_path() / ("limbus_hrit_test_" + name);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

void ExpectInputError(const std::vector<std::filesystem::path>& files, const std::string& needle) {
  try {
    ReadImageInput(files);
    ADD_FAILURE() << "no error for " << files.front();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// Issue 39 S2: sizes come from the headers and bound what is inflated and
// stacked, before any pixel is allocated: a 4 KB bzip2 segment declaring a
// 1-bit 65535 x 65535 image, a bzip2 bomb under a header that declares 2 MB,
// and three small files declaring 0.98e8 pixels each (2.9e8 together, above
// the 2^28 of limits.h). Each was read whole (8.6 GB asked, 1.07 GB and 4.7 GB
// reached) before it was refused.
std::vector<unsigned char> Bzip2Of(const std::vector<unsigned char>& raw) {
  std::vector<char> packed(raw.size() + raw.size() / 100 + 600);
  unsigned n = static_cast<unsigned>(packed.size());
  std::vector<char> in(raw.begin(), raw.end());
  EXPECT_EQ(BZ2_bzBuffToBuffCompress(packed.data(), &n, in.data(), static_cast<unsigned>(in.size()), 9, 0, 0), BZ_OK);
  return {packed.begin(), packed.begin() + n};
}

// Segment 4's headers with record 1 (type, length, bits, columns, lines) and the primary header's data bits set.
std::vector<unsigned char> DeclaringHeader(int bits, int columns, int lines) {
  std::vector<unsigned char> h = Bytes(kMsg4);
  const std::uint32_t header_length =
      (std::uint32_t{h[4]} << 24) | (std::uint32_t{h[5]} << 16) | (std::uint32_t{h[6]} << 8) | h[7];
  h.resize(header_length);
  const std::uint64_t data_bits =
      static_cast<std::uint64_t>(bits) * static_cast<std::uint64_t>(columns) * static_cast<std::uint64_t>(lines);
  for (int k = 0; k < 8; ++k) h[8 + k] = static_cast<unsigned char>(data_bits >> (56 - 8 * k));
  h[19] = static_cast<unsigned char>(bits);
  h[20] = static_cast<unsigned char>(columns >> 8), h[21] = static_cast<unsigned char>(columns);
  h[22] = static_cast<unsigned char>(lines >> 8), h[23] = static_cast<unsigned char>(lines);
  return h;
}

TEST(Hrit, DeclaredSizesBoundWhatIsInflatedAndStacked) {
  std::vector<unsigned char> huge = DeclaringHeader(1, 65535, 65535);
  huge.resize(huge.size() + 4096, 0);
  const auto huge_bz = Write("H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__.bz2", Bzip2Of(huge));
  ASSERT_LT(std::filesystem::file_size(huge_bz), 8192u);
  ExpectInputError({huge_bz}, "header record 1: 65535 x 65535 pixels, more than limbus reads in an image (268435456)");
  // A bomb: 64 MiB of zeros under headers that declare 3712 x 464 10-bit pixels (2.15 MB).
  std::vector<unsigned char> bomb = DeclaringHeader(10, 3712, 464);
  const std::size_t declared = bomb.size() + 3712u * 464u * 10u / 8u;
  bomb.resize(bomb.size() + (64u << 20), 0);
  const auto bomb_bz = Write("bomb.bz2", Bzip2Of(bomb));
  ExpectInputError({bomb_bz}, "more than " + std::to_string(declared) + " bytes decompressed");
  // Three files of 16384 x 6000 1-bit pixels each, data cut: refused at the third, before any is unpacked.
  std::vector<std::filesystem::path> three;
  for (int k = 1; k <= 3; ++k) {
    std::vector<unsigned char> seg = DeclaringHeader(1, 16384, 6000);
    seg.resize(seg.size() + 64, 0);
    three.push_back(Write("stack" + std::to_string(k), seg));
  }
  ExpectInputError(three, "the segments given so far hold 294912000 pixels");
}

TEST(Hrit, BadFilesGiveAnInputErrorNamingTheFileAndTheReason) {
  auto seg4 = Bytes(kMsg4);
  ExpectInputError({Write("truncated", {seg4.begin(), seg4.end() - 1000})}, "truncated");
  auto past_end = seg4;
  past_end.resize(6000);  // the header is 6198 bytes
  ExpectInputError({Write("header_past_end", past_end)}, "past the end");
  auto long_record = seg4;
  long_record[16 + 1] = 0x7f;  // record 1's length now runs past the header
  ExpectInputError({Write("record_past_header", long_record)}, "runs past the header");
  auto agency = Bytes(kMsg4);
  const std::size_t annotation = 16 + 9 + 51 + 3;  // records 0, 1, 2, then record 4's body
  agency[annotation] = 'X';
  ExpectInputError({Write("unknown_agency", agency)}, "unknown agency");
  ExpectInputError({RealFile(kMsg4), RealFile(kB11)}, "mixed images");
  ExpectInputError({RealFile(kMsg3)}, "xRITDecompress");
  ExpectInputError({RealFile(kMsg4), RealFile(kMsg4)}, "given twice");
  // Segment 6 made from segment 5 (record 128's segment number, record 2's LOFF): segment 5 is then missing.
  auto seg6 = Bytes(kMsg5);
  const std::size_t nav = 16 + 9;  // record 2: type, length, 32-byte name, CFAC, LFAC, COFF, LOFF
  const std::int32_t loff6 = -464;
  for (int k = 0; k < 4; ++k) seg6[nav + 3 + 32 + 12 + k] = static_cast<unsigned char>(loff6 >> (24 - 8 * k));
  const std::size_t seg_record = nav + 51 + 64 + 10;  // after records 2, 4 and 5
  ASSERT_EQ(seg6[seg_record], 128);
  seg6[seg_record + 3 + 2 + 1 + 1] = 6;
  const auto name6 = std::string(kMsg5).replace(kMsg5.find("000005"), 6, "000006");
  ExpectInputError({RealFile(kMsg4), Write(name6, seg6)}, "segment 5 missing");
  ExpectInputError({Write("text.txt", {'h', 'e', 'l', 'l', 'o'})}, "not a format limbus reads");
  // Issue 39, W2: a projection longitude no satellite has (the sidecar's range, -180 to 360 deg).
  auto far = Bytes(kMsg4);
  const std::string geos = "GEOS(+000.0)", far_geos = "GEOS(+500.7)";
  std::copy(far_geos.begin(), far_geos.end(), std::search(far.begin(), far.end(), geos.begin(), geos.end()));
  ExpectInputError({Write("far_projection", far)}, "longitude +500.7 is outside -180 to 360 deg");
  // U2: segments whose lines overlap (record 2's LOFF) were "segment ? missing".
  auto overlapping = Bytes(kMsg5);
  const std::int32_t loff_overlap = 100;  // segment 5's LOFF is 0: now its rows start 100 lines into segment 4's
  for (int k = 0; k < 4; ++k)
    overlapping[nav + 3 + 32 + 12 + k] = static_cast<unsigned char>(loff_overlap >> (24 - 8 * k));
  ExpectInputError({RealFile(kMsg4), Write(kMsg5, overlapping)}, "overlap by 100 lines");
  // W4: line times (record 129: per line its number, CDS days and ms, quality) a day later in one
  // segment, or after 2100, are errors naming the file; the Meteosat-9 segments' times agree within minutes.
  auto later = Bytes(kMsg5);
  const std::size_t times = seg_record + 13 + 3;  // record 129's body, after record 128 (13 bytes)
  ASSERT_EQ(later[seg_record + 13], 129);
  const std::size_t lines_in_record = 464;
  for (std::size_t k = 0; k < lines_in_record; ++k) {
    const std::size_t at = times + 13 * k + 4;  // CDS days, big-endian
    const int days = (later[at] << 8 | later[at + 1]) + 1;
    later[at] = static_cast<unsigned char>(days >> 8), later[at + 1] = static_cast<unsigned char>(days & 0xff);
  }
  ExpectInputError({RealFile(kMsg4), Write(kMsg5, later)}, "the line times span 24.1 h");
  auto far_future = Bytes(kMsg5);
  far_future[times + 4] = 0xff, far_future[times + 5] = 0xff;  // day 65535 of 1958: 2137
  ExpectInputError({RealFile(kMsg4), Write(kMsg5, far_future)}, "'s time is after 2100-01-01");
  // W11: a segment of another channel (record 128) among the image's.
  auto other_channel = Bytes(kMsg5);
  ASSERT_EQ(other_channel[seg_record + 3 + 2], 9);  // IR_108
  other_channel[seg_record + 3 + 2] = 10;
  ExpectInputError({RealFile(kMsg4), Write(kMsg5, other_channel)}, "record 128's spacecraft and channel");
}

// The 10-bit unpacking takes four pixels from each five bytes and the rest
// (count % 4) one by one: a segment cut to 3711 x 463 pixels (1718193, one past
// a multiple of four, each line starting mid-byte) against the bit-by-bit decode.
TEST(Hrit, TenBitPixelsOfAnOddCountEqualAnIndependentDecode) {
  auto seg = Bytes(kMsg4);
  const std::size_t structure = 16;  // record 1: type, length, bits per pixel, columns, lines, compression
  ASSERT_EQ(seg[structure], 1);
  seg[structure + 4] = 3711 >> 8, seg[structure + 5] = 3711 & 255;
  seg[structure + 6] = 463 >> 8, seg[structure + 7] = 463 & 255;
  const HritFile f = ReadHritFile(Write("odd_count", seg));
  ASSERT_EQ(f.header.columns, 3711);
  ASSERT_EQ(f.header.lines, 463);
  const cv::Mat counts = UnpackHritPixels(f);
  long long mismatches = 0;
  for (int r = 0; r < counts.rows; ++r)
    for (int c = 0; c < counts.cols; ++c)
      mismatches += counts.at<std::uint16_t>(r, c) !=
                    BitByBit(f.bytes, f.header.header_length, static_cast<std::uint64_t>(r) * 3711u + c, 10);
  EXPECT_EQ(mismatches, 0);
}

TEST(Hrit, AFuzzerFoundLineNumberOutOfRangeIsAnInputError) {
  // tests/fuzz/corpus/hrit/regression-line-overflow.bin: record 131 with LINE:=2.75e30.
  std::ifstream in(test::SourceDir() / "tests/fuzz/corpus/hrit/regression-line-overflow.bin", std::ios::binary);
  std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), {}};
  ASSERT_FALSE(bytes.empty());
  EXPECT_THROW(ParseHrit(bytes, "regression"), InputError);
}

TEST(Hrit, ParseHritNeverReadsPastTheBytes) {
  const auto seg = Bytes(kMsg4);
  for (std::size_t n : {0ul, 3ul, 15ul, 16ul, 17ul, 100ul, 6197ul}) {
    try {
      ParseHrit({seg.begin(), seg.begin() + static_cast<long>(n)}, "cut");
      ADD_FAILURE() << "no error at " << n << " bytes";
    } catch (const InputError&) {
    }
  }
}

// Record 3 is the CGMS global specification's, not JMA's alone: an image whose
// counts fall with temperature, distributed under an EUMETSAT-style name (as
// relayed missions are), is turned round by it like a JMA one. Built from the
// Meteosat-9 segments: every 10-bit count c becomes 1023 - c (each data bit
// inverted; 3712 x 464 x 10 bits fill the data field exactly) and a record 3
// saying 0 is 330 K and 1023 is 180 K goes into the header.
std::vector<unsigned char> WithFallingCounts(std::vector<unsigned char> seg) {
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t{seg[at]} << 24) | (std::uint32_t{seg[at + 1]} << 16) | (std::uint32_t{seg[at + 2]} << 8) |
           seg[at + 3];
  };
  const std::uint32_t header_length = be32(4);
  for (std::size_t i = header_length; i < seg.size(); ++i) seg[i] = static_cast<unsigned char>(~seg[i]);
  const std::string table = "$HALFTONE:=10\r\n_NAME:=INFRARED\r\n_UNIT:=KELVIN\r\n0:=330.0\r\n1023:=180.0\r\n";
  std::vector<unsigned char> record = {3, static_cast<unsigned char>((table.size() + 3) >> 8),
                                       static_cast<unsigned char>((table.size() + 3) & 0xff)};
  record.insert(record.end(), table.begin(), table.end());
  seg.insert(seg.begin() + 16, record.begin(), record.end());  // after the 16-byte primary header
  const std::uint32_t longer = header_length + static_cast<std::uint32_t>(record.size());
  for (int k = 0; k < 4; ++k) seg[4 + static_cast<std::size_t>(k)] = static_cast<unsigned char>(longer >> (24 - 8 * k));
  return seg;
}

TEST(Hrit, FallingCountsUnderAnEumetsatNameAreTurnedRoundByRecord3) {
  const std::string seg4_name = "H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__",
                    seg5_name = "H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__";
  const auto dir = std::filesystem::temp_directory_path() / "limbus_hrit_record3";
  std::filesystem::create_directories(dir);
  for (const auto& name : {seg4_name, seg5_name}) {
    const auto bytes = WithFallingCounts(Bytes(name));
    std::ofstream(dir / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  std::filesystem::copy_file(RealFile(kMsgPro), dir / kMsgPro, std::filesystem::copy_options::overwrite_existing);
  const ImageInput original = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5)});
  const ImageInput falling = ReadImageInput({dir / seg4_name, dir / seg5_name});
  EXPECT_EQ(cv::norm(original.image, falling.image, cv::NORM_INF), 0.0);  // 1023 - (1023 - c) = c: disk bright
  EXPECT_EQ(falling.metadata->band, Band::kInfrared);
  bool noted = false;
  for (const auto& n : falling.notes) noted |= n.find("data function (record 3): INFRARED in KELVIN") == 0;
  EXPECT_TRUE(noted);
  // A usable edge: the pipeline keeps points (with the counts dark, none: "0 kept of N found").
  const DiskReport r = RunDiskPipeline(falling.image, *falling.metadata);
  EXPECT_GT(r.counts.at(PointFlag::kKept), 1000);
}

// A file set as users give it (dir/*): a prologue of another mission is set
// aside with a note, an epilogue is not in the way; two SEVIRI prologues, or
// one of another image, are errors naming the files.
TEST(Hrit, ProloguesAreOfTheSegmentsImageOrSetAsideOrRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "limbus_hrit_prologues";
  std::filesystem::create_directories(dir);
  // The Meteosat-9 prologue as a Meteosat-7 one (its annotation, record 4, says so; same length).
  std::vector<unsigned char> foreign = Bytes(kMsgPro);
  const std::string from = "H-000-MSG2__", to = "L-000-MTP___";
  const auto at = std::search(foreign.begin(), foreign.end(), from.begin(), from.end());
  ASSERT_NE(at, foreign.end());
  std::copy(to.begin(), to.end(), at);
  const auto foreign_path = dir / "L-000-MTP___-MET7________-_________-PRO______-201010111400-__";
  std::ofstream(foreign_path, std::ios::binary)
      .write(reinterpret_cast<const char*>(foreign.data()), static_cast<std::streamsize>(foreign.size()));
  const auto epilogue = RealFile("H-000-MSG2__-MSG2________-_________-EPI______-201010111400-__");
  const ImageInput in = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5), foreign_path, epilogue});
  bool set_aside = false;
  for (const auto& n : in.notes) set_aside |= n.find("a prologue of MTP") != std::string::npos;
  EXPECT_TRUE(set_aside);
  // The SEVIRI prologue beside the segments is still found and used (Earth model type 1: half a pixel).
  const ImageInput plain = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5), RealFile(kMsgPro)});
  EXPECT_EQ(ImageMetadataToJson(*in.metadata), ImageMetadataToJson(*plain.metadata));

  const auto copy = dir / kMsgPro;
  std::filesystem::copy_file(RealFile(kMsgPro), copy, std::filesystem::copy_options::overwrite_existing);
  ExpectInputError({RealFile(kMsg4), RealFile(kMsg5), RealFile(kMsgPro), copy}, "a second SEVIRI prologue");
  ExpectInputError(
      {RealFile(kMsg4), RealFile(kMsg5), RealFile("H-000-MSG4__-MSG4________-_________-PRO______-202105260000-__")},
      "the prologue is of the image of 202105260000");
}

// A folder of two slots given as dir/* (issue 38): the prologue and epilogue
// of the segments' slot are used, the other slot's set aside with a note; the
// segments of two slots are refused, pointing to limbus batch.
TEST(Hrit, AnotherSlotsPrologueAndEpilogueAreSetAside) {
  const std::string vis = "H-000-MSG4__-MSG4________-VIS006___-000004___-202105260600-__";
  std::vector<std::filesystem::path> both{RealFile(vis)};
  for (const char* kind : {"PRO", "EPI"})
    for (const char* slot : {"202105260000", "202105260600"})
      both.push_back(RealFile(std::string("H-000-MSG4__-MSG4________-_________-") + kind + "______-" + slot + "-__"));
  const ImageInput in = ReadImageInput(both);
  bool pro = false, epi = false;
  for (const auto& n : in.notes) {
    pro |= n == "1 SEVIRI prologues of other slots set aside (the segments' slot is 202105260600)";
    epi |= n == "1 SEVIRI epilogues of other slots set aside";
  }
  EXPECT_TRUE(pro && epi);
  const ImageInput own =
      ReadImageInput({RealFile(vis), RealFile("H-000-MSG4__-MSG4________-_________-PRO______-202105260600-__")});
  EXPECT_EQ(ImageMetadataToJson(*in.metadata), ImageMetadataToJson(*own.metadata));
  ExpectInputError({RealFile(vis), RealFile("H-000-MSG4__-MSG4________-VIS006___-000004___-202105260000-__")},
                   "they are of two slots (202105260600, 202105260000): limbus batch FOLDER runs each image");
}

// SEVIRI HRV: two segments of the lower window stack to 5568 x 928 at the
// HRV grid's step (CFAC three times VIS/IR's) with the epilogue's window in a
// note; satpy gives the same pixels and positions (tests/satpy/). Without the
// epilogue, which holds the windows, it is an error that names the file.
TEST(Hrit, HrvSegmentsOfTheLowerWindowReadWithTheirWindow) {
  const std::string seg12 = "H-000-MSG2__-MSG2________-HRV______-000012___-201010111400-__",
                    seg13 = "H-000-MSG2__-MSG2________-HRV______-000013___-201010111400-__";
  const ImageInput in = ReadImageInput({RealFile(seg13), RealFile(seg12)});
  EXPECT_EQ(in.image.cols, 5568);
  EXPECT_EQ(in.image.rows, 928);
  EXPECT_EQ(in.metadata->band, Band::kVisible);
  bool window = false;
  for (const auto& n : in.notes) window |= n.find("HRV lower window, columns 1413-6980") == 0;
  EXPECT_TRUE(window);
  const auto dir = std::filesystem::temp_directory_path() / "limbus_hrit_hrv_alone";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(RealFile(seg12), dir / seg12, std::filesystem::copy_options::overwrite_existing);
  ExpectInputError({dir / seg12}, "need their image's epilogue");
}

// A set as users give it (dir/*): one channel chosen with --channel, the
// others set aside with a note; several channels without it are mixed images
// whose error says --channel, and a channel that is not there is named.
TEST(Hrit, ChannelChoosesTheSegmentsOfOneChannelAmongTheFiles) {
  const std::vector<std::filesystem::path> all = {
      RealFile(kMsg4),
      RealFile(kMsg5),
      RealFile("H-000-MSG2__-MSG2________-HRV______-000012___-201010111400-__"),
      RealFile("H-000-MSG2__-MSG2________-HRV______-000013___-201010111400-__"),
      RealFile(kMsgPro),
      RealFile("H-000-MSG2__-MSG2________-_________-EPI______-201010111400-__")};
  ReadOptions ir;
  ir.channel = "IR_108";
  const ImageInput a = ReadImageInput(all, ir);
  EXPECT_EQ(a.image.cols, 3712);
  EXPECT_EQ(a.image.rows, 928);
  EXPECT_EQ(a.channel, "IR_108");
  bool noted = false;
  for (const auto& n : a.notes) noted |= n == "2 segments of HRV set aside: --channel IR_108";
  EXPECT_TRUE(noted);
  ReadOptions hrv;
  hrv.channel = "HRV";
  EXPECT_EQ(ReadImageInput(all, hrv).image.cols, 5568);
  ExpectInputError(all, "chooses one channel's among them");
  try {
    ReadOptions vis;
    vis.channel = "VIS006";
    ReadImageInput(all, vis);
    ADD_FAILURE() << "no error for a channel not among the files";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--channel VIS006: no segment of that channel"), std::string::npos)
        << e.what();
  }
}

// SEVIRI's grid starts in the south-east (negative CFAC and LFAC): north down,
// east left in the stored image; JMA's in the north-west.
TEST(Hrit, OrientationOfTheStoredImageFollowsTheGrid) {
  const ImageInput msg = ReadImageInput({RealFile(kMsg4), RealFile(kMsg5)});
  const ImageOrientation m = OrientationOf(*msg.metadata);
  EXPECT_FALSE(m.north_up);
  EXPECT_FALSE(m.east_right);
  const ImageOrientation h = OrientationOf(*ReadImageInput({RealFile(kB11)}).metadata);
  EXPECT_TRUE(h.north_up);
  EXPECT_TRUE(h.east_right);
}

}  // namespace
}  // namespace limbus
