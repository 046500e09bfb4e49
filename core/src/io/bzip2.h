// Internal: bzip2 for the readers of JMA's files (HRIT segments and Himawari
// Standard Data come bzip2-compressed from JMA and the public archives).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "limbus/io/limits.h"

namespace limbus::internal {

// At most one full Himawari 0.5 km segment and its header, decompressed.
inline constexpr std::size_t kMaxSegmentBytes = 2 * static_cast<std::size_t>(kMaxImagePixels) + (16u << 20);

// A bzip2 file, which may hold several concatenated streams (as JMA's do),
// decompressed; InputError naming `source` when it is corrupt, truncated or
// larger than `limit` bytes decompressed (a "bzip2 bomb" stops there, its
// buffer never grown past the limit).
std::vector<unsigned char> Bunzip2(const std::vector<unsigned char>& in, const std::string& source,
                                   std::size_t limit = kMaxSegmentBytes);

// At most the first n bytes of the data a bzip2 file holds (fewer when it is
// shorter or corrupt): enough to tell the format within.
std::vector<unsigned char> Bunzip2Head(const std::vector<unsigned char>& in, std::size_t n);

}  // namespace limbus::internal
