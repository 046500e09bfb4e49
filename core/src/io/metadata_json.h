// Internal: metadata from an already parsed JSON value (scenarios embed it).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "limbus/io/metadata.h"

namespace limbus::internal {

ImageMetadata ParseImageMetadataJson(const nlohmann::json& doc, const std::string& source);

}  // namespace limbus::internal
