// Modules: shared objects limbus loads when a run first needs what they hold
// (the image codecs, core/src/io/image_codecs.h; the program's VTK views,
// app/viewer/render_module.h), so that a run that needs none of it does not
// load, relocate and start the libraries they bring (OpenCV's imgcodecs and
// GDAL, VTK and OpenGL: most of a run's start-up otherwise).
#pragma once

#include <filesystem>
#include <mutex>
#include <string>

namespace limbus {

// dlopen()s `file` (RTLD_NOW | RTLD_LOCAL, never closed: its functions are
// used until the process ends) and returns what its one symbol `entry`, an
// extern "C" function `const void* entry()` (that type exactly: a call through
// another is undefined), returns: a table whose first member is a
// `const char*`, the LIMBUS_VERSION_STRING of the build that made the module.
// std::runtime_error "cannot load the WHAT FILE: WHY (HINT)" when the file
// cannot be loaded, lacks `entry`, or is another version's.
const void* LoadModuleTable(const std::filesystem::path& file, const char* entry, const std::string& what,
                            const std::string& hint);

// The table of Table's module (LoadModuleTable of file(), entry, what, hint),
// loaded on the first call, thread-safe; a failed load is retried on the next
// call (and fails the same way).
template <typename Table, typename File>
const Table& ModuleTable(const File& file, const char* entry, const std::string& what, const std::string& hint) {
  static std::mutex mutex;
  static const Table* table = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (table == nullptr) table = static_cast<const Table*>(LoadModuleTable(file(), entry, what, hint));
  return *table;
}

// The folder liblimbus_core was loaded from (the build tree's core/ or the
// installed libdir); std::runtime_error when it cannot be told.
std::filesystem::path CoreLibraryFolder();

}  // namespace limbus
