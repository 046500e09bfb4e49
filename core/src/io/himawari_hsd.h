// Internal: Himawari Standard Data (HSD), the format JMA and the public
// archives distribute Himawari-8/9 AHI images in (HS_H08_YYYYMMDD_HHMM_Bnn_
// FLDK_Rrr_Sssnn.DAT, plain or .bz2), read from JMA's "Himawari Standard Data
// User's Guide" (version 1.3): eleven little- or big-endian header blocks
// (basic, data, projection, navigation, calibration, inter-calibration,
// segment, navigation correction, observation time, error, spare) and the
// counts, 16 bits a pixel.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "limbus/io/image_input.h"

namespace limbus::internal {

// Header block 1's opening (block number 1, its 282-byte length, 11 blocks).
bool LooksLikeHimawariHsd(const unsigned char* head, std::size_t n);

// Any subset of one image's segments (one band, one time), in any order,
// stacked by their first lines; InputError naming the file, the block and
// the field for anything else.
ImageInput ReadHimawariHsd(const std::vector<std::filesystem::path>& files, const ReadOptions& options);

// One segment from memory (plain or bzip2), for the fuzz harness.
ImageInput ReadHimawariHsdMemory(std::vector<unsigned char> bytes, const std::string& source);

}  // namespace limbus::internal
