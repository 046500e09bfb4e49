// Private: the HRIT segments of one image, stacked, with derived metadata.
#pragma once

#include <filesystem>
#include <vector>

#include "limbus/io/image_input.h"

namespace limbus::internal {

ImageInput ReadHritImage(const std::vector<std::filesystem::path>& paths);

}  // namespace limbus::internal
