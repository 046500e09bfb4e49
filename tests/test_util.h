// Shared helpers for limbus's tests.
#pragma once

#include <filesystem>
#include <string>

#include "limbus/io/metadata.h"

namespace limbus::test {

inline std::filesystem::path SourceDir() { return LIMBUS_SOURCE_DIR; }
inline std::filesystem::path ResourcePath(const std::string& relative) { return SourceDir() / "resources" / relative; }
inline ImageMetadata LoadSample(const std::string& name) { return LoadImageMetadata(ResourcePath("meta/" + name)); }

}  // namespace limbus::test
