// A SEVIRI native file written from IR_108 counts and the real Meteosat-9
// prologue (tests/data/realdata): the layout of the MSG Level 1.5 Native
// Format File Definition as satpy's seviri_l1b_native reads it (see
// seviri_native_test.cc for what that does and does not show). For the native
// reader's tests and benchmarks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "test_util.h"

namespace limbus::test {

inline std::vector<unsigned char> Bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline void Put(std::vector<unsigned char>* b, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) b->push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xff));
}

// One 80-byte ASCII record: name and ": " in 30 bytes, the value in 50.
inline void Record(std::vector<unsigned char>* b, const std::string& name, const std::string& value) {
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
  std::string south_text;         // when not empty, the header's SouthLineSelectedRectangle as written
  int corrupt_line_channel = -1;  // a line whose record names channel 1 instead
  std::size_t truncate_to = 0;
  int blank_lines = 0;              // the first lines' records all zeros (missing lines)
  std::uint16_t last_line_day = 0;  // when not 0, the last line's CDS day (the others 19276: 2010-10-11)
};

// Counts pattern for a channel other than IR_108: its own value per line.
inline std::uint16_t OtherCount(int row, int col) { return static_cast<std::uint16_t>((row * 7 + col) % 1024); }

// Writes `path`; the 16-bit counts of IR_108 (< 1024) line by line from the rectangle's south line.
inline void WriteNative(const std::filesystem::path& path, const NativeFile& f, const cv::Mat& ir108) {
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
      {"SouthLineSelectedRectangle", f.south_text.empty() ? std::to_string(f.south) : f.south_text},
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
  const auto pro = Bytes(RealFile(kMsgPro));
  const std::size_t header_length =
      (std::size_t{pro[4]} << 24) | (std::size_t{pro[5]} << 16) | (std::size_t{pro[6]} << 8) | std::size_t{pro[7]};
  b.insert(b.end(), pro.begin() + static_cast<std::ptrdiff_t>(header_length), pro.end());
  b.resize(b.size() + 19786, 0);  // IMPFConfiguration
  for (int r = 0; r < lines; ++r) {
    for (int ch = 1; ch <= 11; ++ch) {
      if (f.bands[static_cast<std::size_t>(ch - 1)] != 'X') continue;
      const std::size_t record_start = b.size();
      b.resize(b.size() + 38, 0);
      b.push_back(1);
      Put(&b, 322, 2);
      b.resize(b.size() + 10, 0);
      Put(&b, static_cast<std::uint64_t>(f.south + r), 4);
      b.push_back(static_cast<unsigned char>(r == f.corrupt_line_channel ? 1 : ch));
      Put(&b, r == lines - 1 && f.last_line_day != 0 ? f.last_line_day : 19276, 2);  // 2010-10-11
      Put(&b, static_cast<std::uint64_t>(50400000 + r * 300), 4);                    // 14:00:00 + 0.3 s per line
      b.insert(b.end(), {1, 1, 1});
      std::uint64_t acc = 0;
      int bits = 0;
      for (int c = 0; c < columns; ++c) {
        const std::uint16_t v = ch == 9 ? ir108.at<std::uint16_t>(r, c) : OtherCount(r, c);
        acc = (acc << 10) | v;
        bits += 10;
        while (bits >= 8) b.push_back(static_cast<unsigned char>((acc >> (bits -= 8)) & 0xff));
      }
      if (r < f.blank_lines) std::fill(b.begin() + static_cast<std::ptrdiff_t>(record_start), b.end(), 0);
    }
  }
  if (f.truncate_to > 0) b.resize(f.truncate_to);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace limbus::test
