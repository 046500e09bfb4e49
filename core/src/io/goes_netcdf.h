// Private: GOES-R ABI L1b (Rad) and L2 (CMI) netCDF through libnetcdf.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "limbus/io/image_input.h"

namespace limbus::internal {

// options.wanted: only those pixels' chunks are read (ImageInput::wanted_only).
ImageInput ReadGoesNetcdf(const std::filesystem::path& path, const ReadOptions& options = {});
// The same from bytes in memory (the fuzz harness); `source` names them in errors.
ImageInput ReadGoesNetcdfMemory(std::vector<unsigned char> bytes, const std::string& source);

}  // namespace limbus::internal
