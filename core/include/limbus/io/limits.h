// limbus/io/limits.h -- how much of an untrusted input limbus reads.
//
// Every JSON file (metadata, scenario, observations, reports) is read to at
// most kMaxTextFileBytes; a longer one (or /dev/zero) is an error naming the
// file, not a read until memory runs out. An image file may hold at most
// kMaxImagePixels, checked from the PNG header before any pixel is decoded
// (other formats: OpenCV's own limit, reported the same way). The limits are
// far above any operational product: a 10^5-exposure observation file is
// about 60 MB; Himawari's 0.5 km band is 22000^2 = 4.8e8 pixels in 10
// segments of 4.8e7.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace limbus {

inline constexpr std::uintmax_t kMaxTextFileBytes = 256ull << 20;  // 256 MiB
inline constexpr std::uint64_t kMaxImagePixels = 1ull << 28;       // 2.7e8, e.g. 16384 x 16384

// InputError "<path>: the <what> is not a regular file (...)" for a FIFO, a
// device or a socket: opening a FIFO waits for a writer that may never come,
// and a device has no end. Symbolic links to regular files are followed.
void RequireRegularFile(const std::filesystem::path& path, const std::string& what);

// The whole file as text (a regular file: RequireRegularFile); InputError "<path>: cannot open the <what>" or
// "<path>: the <what> is larger than ... (limit ...)".
std::string ReadTextFile(const std::filesystem::path& path, const std::string& what,
                         std::uintmax_t max_bytes = kMaxTextFileBytes);

// The whole file's bytes (a regular file); InputError "<path>: the <what> is N
// MiB, larger than ..." before anything is read when it is over `max_bytes`.
std::vector<unsigned char> ReadBinaryFile(const std::filesystem::path& path, const std::string& what,
                                          std::uintmax_t max_bytes);

}  // namespace limbus
