#include "io/image_codecs.h"

#include <filesystem>
#include <mutex>
#include <stdexcept>

#include <dlfcn.h>

#include "limbus_config.h"

namespace limbus::internal {
namespace {

// The folder liblimbus_core was loaded from.
std::filesystem::path CoreLibraryFolder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&ImageCodecs), &info) == 0 || info.dli_fname == nullptr)
    throw std::runtime_error("cannot tell where liblimbus_core was loaded from (dladdr failed)");
  std::error_code ignored;
  const std::filesystem::path folder = std::filesystem::path(info.dli_fname).parent_path();
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(folder, ignored);
  return canonical.empty() ? folder : canonical;
}

const ImageCodecsV1* Load() {
  const std::filesystem::path path = CoreLibraryFolder() / kImageCodecsFile;
  auto fail = [&](const std::string& why) {
    return std::runtime_error("cannot load the image codecs " + path.string() + ": " + why +
                              " (it is built and installed beside liblimbus_core; PNG, TIFF and JPEG files need it)");
  };
  dlerror();
  // Never closed: the table's functions are used until the process ends.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = dlerror();
    throw fail(e ? e : "dlopen failed");
  }
  using Entry = const ImageCodecsV1* (*)();
  const auto entry = reinterpret_cast<Entry>(dlsym(handle, kImageCodecsEntry));
  if (entry == nullptr) throw fail(std::string("no symbol ") + kImageCodecsEntry);
  const ImageCodecsV1* codecs = entry();
  if (codecs == nullptr || codecs->limbus_version == nullptr ||
      std::string(codecs->limbus_version) != LIMBUS_VERSION_STRING)
    throw fail(std::string("it is limbus ") + (codecs && codecs->limbus_version ? codecs->limbus_version : "?") +
               "'s, this is " + LIMBUS_VERSION_STRING);
  return codecs;
}

}  // namespace

const ImageCodecsV1& ImageCodecs() {
  // A failed load is retried on the next call (and fails the same way).
  static std::mutex mutex;
  static const ImageCodecsV1* codecs = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (codecs == nullptr) codecs = Load();
  return *codecs;
}

}  // namespace limbus::internal
