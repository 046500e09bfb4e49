// Himawari Standard Data segment files written for the tests from JMA's
// "Himawari Standard Data User's Guide" (version 1.3, section 5: the eleven
// header blocks and their fields, sizes and byte order), not from limbus's
// reader: header block sizes 282, 50, 127, 139, 147, 259, 47, 8: 21 + 10 n + 40,
// 9: 5 + 10 n + 40, 10: 7 + 4 n + 40 (a 4-byte length), 11: 259.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace limbus::test {

struct HsdSpec {
  std::string satellite = "Himawari-8";
  int band = 11;
  double wavelength_um = 8.6;
  int columns = 1100, lines_per_segment = 110, segments = 10;
  double sub_lon_deg = 140.7;
  // The 2 km grid at a fifth of its size (5500 columns: CFAC 20466275, COFF 2750.5).
  std::uint32_t cfac = 4093255, lfac = 4093255;
  float coff = 550.5f, loff = 550.5f;
  double distance_km = 42164.0, req_km = 6378.1370, rpol_km = 6356.7523;
  double start_mjd = 59112.46528;  // 2020-09-20 11:10 UTC
  int timeline = 1110;
  double gain = -0.0014, offset = 16.5;  // infrared: the counts fall as the radiance rises
  int valid_bits = 12;
  std::uint16_t error_count = 65535, outside_count = 65534;
  bool big_endian = false;
  double rotation_microrad = 0.0;
};

class HsdBytes {
 public:
  explicit HsdBytes(bool big) : big_(big) {}
  void U(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) {
      const int shift = big_ ? 8 * (n - 1 - i) : 8 * i;
      b.push_back(static_cast<unsigned char>((v >> shift) & 0xff));
    }
  }
  void F8(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    U(bits, 8);
  }
  void F4(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    U(bits, 4);
  }
  void Text(const std::string& s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) b.push_back(i < s.size() ? static_cast<unsigned char>(s[i]) : 0);
  }
  void Zeros(std::size_t n) { b.insert(b.end(), n, 0); }
  std::vector<unsigned char> b;

 private:
  bool big_;
};

// The guide's file name: HS_H08_YYYYMMDD_HHMM_Bnn_FLDK_R20_Sssnn.DAT.
inline std::string HsdName(const HsdSpec& s, int segment) {
  char name[96];
  std::snprintf(name, sizeof name, "HS_H08_20200920_%04d_B%02d_FLDK_R20_S%02d%02d.DAT", s.timeline, s.band, segment,
                s.segments);
  return name;
}

// Segment `segment` (1-based) with counts count(column, line) (0-based, the line of the full disk).
inline std::filesystem::path WriteHsdSegment(const std::filesystem::path& dir, const HsdSpec& s, int segment,
                                             const std::function<std::uint16_t(int, int)>& count) {
  HsdBytes h(s.big_endian);
  const int first_line = (segment - 1) * s.lines_per_segment + 1;
  const double seg_start = s.start_mjd + (segment - 1) * 60.0 / 86400.0, seg_end = seg_start + 55.0 / 86400.0;
  const std::uint32_t data_length = 2u * static_cast<std::uint32_t>(s.columns * s.lines_per_segment);
  const std::uint32_t header_length =
      282 + 50 + 127 + 139 + 147 + 259 + 47 + (21 + 40) + (5 + 10 * 2 + 40) + (7 + 40) + 259;
  // 1: basic information.
  h.U(1, 1), h.U(282, 2), h.U(11, 2), h.U(s.big_endian ? 1 : 0, 1);
  h.Text(s.satellite, 16), h.Text("MSC", 16), h.Text("FLDK", 4), h.Text("OP", 2), h.U(s.timeline, 2);
  h.F8(seg_start), h.F8(seg_end), h.F8(seg_end + 0.001), h.U(header_length, 4), h.U(data_length, 4);
  h.Zeros(4), h.Text("1.3", 32), h.Text(HsdName(s, segment), 128), h.Zeros(40);
  // 2: data information.
  h.U(2, 1), h.U(50, 2), h.U(16, 2), h.U(static_cast<std::uint64_t>(s.columns), 2),
      h.U(static_cast<std::uint64_t>(s.lines_per_segment), 2), h.U(0, 1), h.Zeros(40);
  // 3: projection information.
  h.U(3, 1), h.U(127, 2), h.F8(s.sub_lon_deg), h.U(s.cfac, 4), h.U(s.lfac, 4), h.F4(s.coff), h.F4(s.loff);
  h.F8(s.distance_km), h.F8(s.req_km), h.F8(s.rpol_km);
  const double e2 = (s.req_km * s.req_km - s.rpol_km * s.rpol_km) / (s.req_km * s.req_km);
  h.F8(e2), h.F8(s.rpol_km * s.rpol_km / (s.req_km * s.req_km)), h.F8(s.req_km * s.req_km / (s.rpol_km * s.rpol_km));
  h.F8(s.distance_km * s.distance_km - s.req_km * s.req_km), h.U(4, 2), h.U(4, 2), h.Zeros(40);
  // 4: navigation information (the actual orbit: near the nominal point).
  h.U(4, 1), h.U(139, 2), h.F8(seg_start), h.F8(s.sub_lon_deg + 0.01), h.F8(0.02), h.F8(s.distance_km + 1.0);
  h.F8(s.sub_lon_deg), h.F8(0.0), h.Zeros(48), h.Zeros(40);
  // 5: calibration information (infrared layout: Planck's c0-c2 and the constants).
  h.U(5, 1), h.U(147, 2), h.U(static_cast<std::uint64_t>(s.band), 2), h.F8(s.wavelength_um);
  h.U(static_cast<std::uint64_t>(s.valid_bits), 2), h.U(s.error_count, 2), h.U(s.outside_count, 2);
  h.F8(s.gain), h.F8(s.offset);
  for (double c : {-0.1, 1.0, -1e-6, 0.1, 1.0, 1e-6, 2.9979e8, 6.6261e-34, 1.3806e-23}) h.F8(c);
  h.Zeros(40);
  // 6: inter-calibration information.
  h.U(6, 1), h.U(259, 2), h.Zeros(8 * 8 + 4 * 2 + 128 + 56);
  // 7: segment information.
  h.U(7, 1), h.U(47, 2), h.U(static_cast<std::uint64_t>(s.segments), 1), h.U(static_cast<std::uint64_t>(segment), 1),
      h.U(static_cast<std::uint64_t>(first_line), 2), h.Zeros(40);
  // 8: navigation correction, no shift records.
  h.U(8, 1), h.U(21 + 40, 2), h.F4(static_cast<float>(s.columns) / 2), h.F4(static_cast<float>(s.columns) / 2);
  h.F8(s.rotation_microrad), h.U(0, 2), h.Zeros(40);
  // 9: observation times, at the segment's first and last lines.
  h.U(9, 1), h.U(5 + 10 * 2 + 40, 2), h.U(2, 2);
  h.U(static_cast<std::uint64_t>(first_line), 2), h.F8(seg_start);
  h.U(static_cast<std::uint64_t>(first_line + s.lines_per_segment - 1), 2), h.F8(seg_end);
  h.Zeros(40);
  // 10: error information (a 4-byte length), none.
  h.U(10, 1), h.U(7 + 40, 4), h.U(0, 2), h.Zeros(40);
  // 11: spare.
  h.U(11, 1), h.U(259, 2), h.Zeros(256);
  for (int r = 0; r < s.lines_per_segment; ++r)
    for (int m = 0; m < s.columns; ++m) h.U(count(m, first_line - 1 + r), 2);
  const std::filesystem::path path = dir / HsdName(s, segment);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(h.b.data()), static_cast<std::streamsize>(h.b.size()));
  return path;
}

}  // namespace limbus::test
