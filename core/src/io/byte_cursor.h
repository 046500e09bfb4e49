// Private: big-endian reads from a byte buffer, each checked against its end
// (the HRIT and SEVIRI native readers), CCSDS day-segmented time, and the
// big-endian bit streams of 1- to 16-bit pixels.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "limbus/common/errors.h"

namespace limbus::internal {

inline constexpr long long kCdsEpochUnixDays = -4383;  // 1958-01-01 is 4383 days before 1970-01-01

// Big-endian reads (little-endian after SetLittleEndian: Himawari Standard
// Data) from [begin, end) of a buffer, each checked against the end; `where`
// names the record in messages.
class ByteCursor {
 public:
  ByteCursor(const std::vector<unsigned char>& b, std::size_t begin, std::size_t end, std::string source,
             std::string where)
      : b_(b), at_(begin), end_(end), source_(std::move(source)), where_(std::move(where)) {}
  std::uint64_t Unsigned(int bytes) {
    Need(static_cast<std::size_t>(bytes));
    std::uint64_t v = 0;
    if (little_) {
      for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | b_[at_ + static_cast<std::size_t>(i)];
      at_ += static_cast<std::size_t>(bytes);
      return v;
    }
    for (int i = 0; i < bytes; ++i) v = (v << 8) | b_[at_++];
    return v;
  }
  void SetLittleEndian() { little_ = true; }
  std::int32_t Int32() { return static_cast<std::int32_t>(static_cast<std::uint32_t>(Unsigned(4))); }
  double Float64() {
    const std::uint64_t bits = Unsigned(8);
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  float Float32() {
    const auto bits = static_cast<std::uint32_t>(Unsigned(4));
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  std::string Text(std::size_t n) {
    Need(n);
    std::string s(reinterpret_cast<const char*>(b_.data() + at_), n);
    at_ += n;
    return s;
  }
  void Skip(std::size_t n) {
    Need(n);
    at_ += n;
  }
  std::size_t left() const { return end_ - at_; }
  std::size_t at() const { return at_; }

 private:
  void Need(std::size_t n) const {
    if (n > end_ - at_)
      throw InputError(source_ + ": " + where_ + " ends at byte " + std::to_string(end_) + ", but " +
                       std::to_string(n) + " more bytes are needed at byte " + std::to_string(at_) +
                       " (truncated or corrupt file)");
  }
  const std::vector<unsigned char>& b_;
  std::size_t at_, end_;
  std::string source_, where_;
  bool little_ = false;
};

// CCSDS day segmented time: days since 1958-01-01 (u16) and milliseconds of the day (u32).
inline double CdsUnixSeconds(ByteCursor& c) {
  const auto days = static_cast<long long>(c.Unsigned(2));
  const auto ms = static_cast<double>(c.Unsigned(4));
  return static_cast<double>((days + kCdsEpochUnixDays) * 86400) + ms / 1000.0;
}

// `count` pixels of `bits` (1 to 16) each from a big-endian bit stream of
// `bytes` bytes, most significant bit first (SEVIRI's 10-bit packing); the
// caller checks that count * bits fits in bytes * 8.
inline void UnpackBits(const unsigned char* data, std::size_t bytes, int bits, std::uint16_t* out, std::size_t count) {
  std::size_t i = 0;
  if (bits == 10) {  // SEVIRI: four pixels in each five bytes, without the per-pixel bounds checks
    const std::size_t groups = std::min(count / 4, bytes / 5);
    for (std::size_t g = 0; g < groups; ++g, i += 4) {
      const unsigned char* b = data + 5 * g;
      const std::uint64_t w = (static_cast<std::uint64_t>(b[0]) << 32) | (static_cast<std::uint64_t>(b[1]) << 24) |
                              (static_cast<std::uint64_t>(b[2]) << 16) | (static_cast<std::uint64_t>(b[3]) << 8) | b[4];
      out[i] = static_cast<std::uint16_t>((w >> 30) & 0x3ff);
      out[i + 1] = static_cast<std::uint16_t>((w >> 20) & 0x3ff);
      out[i + 2] = static_cast<std::uint16_t>((w >> 10) & 0x3ff);
      out[i + 3] = static_cast<std::uint16_t>(w & 0x3ff);
    }
  }
  std::uint64_t bit = static_cast<std::uint64_t>(i) * static_cast<std::uint64_t>(bits);
  for (; i < count; ++i, bit += static_cast<std::uint64_t>(bits)) {
    const std::uint64_t byte = bit >> 3;
    std::uint32_t window = static_cast<std::uint32_t>(data[byte]) << 16;
    if (byte + 1 < bytes) window |= static_cast<std::uint32_t>(data[byte + 1]) << 8;
    if (byte + 2 < bytes) window |= data[byte + 2];
    out[i] = static_cast<std::uint16_t>((window >> (24 - bits - static_cast<int>(bit & 7))) & ((1u << bits) - 1));
  }
}

}  // namespace limbus::internal
