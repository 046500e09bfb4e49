// Shared helpers for limbus's tests.
#pragma once

#include <filesystem>
#include <string>

#include <unistd.h>

#include "limbus/io/metadata.h"

namespace limbus::test {

inline std::filesystem::path SourceDir() { return LIMBUS_SOURCE_DIR; }
inline std::filesystem::path ResourcePath(const std::string& relative) { return SourceDir() / "resources" / relative; }
inline ImageMetadata LoadSample(const std::string& name) { return LoadImageMetadata(ResourcePath("meta/" + name)); }

// The operational files in tests/data/realdata (its README says where from).
inline std::filesystem::path RealFile(const std::string& name) { return SourceDir() / "tests/data/realdata" / name; }
inline const std::string kB11 = "IMG_DK01B11_202009201110_010.hrit.bz2";  // Himawari-8 AHI band 11, segment 1
inline const std::string kMsg4 = "H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__";
inline const std::string kMsg5 = "H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__";
inline const std::string kMsgPro = "H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__";

// An empty folder in the temporary directory, `prefix` and the process id its name (emptied if it was there).
inline std::filesystem::path FreshDir(const std::string& prefix) {
  const auto dir = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace limbus::test
