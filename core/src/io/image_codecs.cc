#include "io/image_codecs.h"

#include "limbus/common/modules.h"

namespace limbus::internal {

const ImageCodecsV1& ImageCodecs() {
  return ModuleTable<ImageCodecsV1>(
      [] { return CoreLibraryFolder() / kImageCodecsFile; }, kImageCodecsEntry, "image codecs",
      "it is built and installed beside liblimbus_core; PNG, TIFF and JPEG files need it");
}

}  // namespace limbus::internal
