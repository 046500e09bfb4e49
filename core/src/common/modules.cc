#include "limbus/common/modules.h"

#include <stdexcept>

#include <dlfcn.h>

#include "limbus_config.h"

namespace limbus {

std::filesystem::path CoreLibraryFolder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&CoreLibraryFolder), &info) == 0 || info.dli_fname == nullptr)
    throw std::runtime_error("cannot tell where liblimbus_core was loaded from (dladdr failed)");
  std::error_code ignored;
  const std::filesystem::path folder = std::filesystem::path(info.dli_fname).parent_path();
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(folder, ignored);
  return canonical.empty() ? folder : canonical;
}

const void* LoadModuleTable(const std::filesystem::path& file, const char* entry, const std::string& what,
                            const std::string& hint) {
  auto fail = [&](const std::string& why) {
    return std::runtime_error("cannot load the " + what + " " + file.string() + ": " + why + " (" + hint + ")");
  };
  dlerror();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = dlerror();
    throw fail(e ? e : "dlopen failed");
  }
  using Entry = const void* (*)();
  const auto function = reinterpret_cast<Entry>(dlsym(handle, entry));
  if (function == nullptr) throw fail(std::string("no symbol ") + entry);
  const void* table = function();
  // The first member of every module's table: the version of the build that made it.
  const char* version = table != nullptr ? *static_cast<const char* const*>(table) : nullptr;
  if (version == nullptr || std::string(version) != LIMBUS_VERSION_STRING)
    throw fail(std::string("it is limbus ") + (version ? version : "?") + "'s, this is " + LIMBUS_VERSION_STRING);
  return table;
}

}  // namespace limbus
