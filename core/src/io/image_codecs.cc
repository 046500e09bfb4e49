#include "io/image_codecs.h"

#include <mutex>

#include "limbus/common/modules.h"

namespace limbus::internal {

const ImageCodecsV1& ImageCodecs() {
  // A failed load is retried on the next call (and fails the same way).
  static std::mutex mutex;
  static const ImageCodecsV1* codecs = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (codecs == nullptr)
    codecs = static_cast<const ImageCodecsV1*>(
        LoadModuleTable(CoreLibraryFolder() / kImageCodecsFile, kImageCodecsEntry, "image codecs",
                        "it is built and installed beside liblimbus_core; PNG, TIFF and JPEG files need it"));
  return *codecs;
}

}  // namespace limbus::internal
