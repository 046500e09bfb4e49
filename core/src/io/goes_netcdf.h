// Private: GOES-R ABI L1b (Rad) and L2 (CMI) netCDF through libnetcdf.
#pragma once

#include <filesystem>

#include "limbus/io/image_input.h"

namespace limbus::internal {

ImageInput ReadGoesNetcdf(const std::filesystem::path& path);

}  // namespace limbus::internal
