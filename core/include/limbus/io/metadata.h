// limbus/io/metadata.h -- the image metadata sidecar (JSON), its schema and
// its checks; the type itself, ImageMetadata, is in geometry/image_metadata.h.
// The schema is documented field by field in docs/metadata.md; every sample in
// resources/meta/ follows it.
//
// A bad file raises MetadataError whose message names the file, the field (as
// a dotted path such as `sensor.cfac`) and the expected range, for example
//   meta.json: field 'sensor.cfac': expected a non-zero finite number, got 0
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "limbus/common/errors.h"
#include "limbus/geometry/image_metadata.h"

namespace limbus {

class MetadataError : public InputError {
 public:
  using InputError::InputError;
};

ImageMetadata LoadImageMetadata(const std::filesystem::path& path);
ImageMetadata ParseImageMetadata(std::string_view json_text, const std::string& source);
// `comment`, when not empty, is written as the sidecar's "comment".
std::string ImageMetadataToJson(const ImageMetadata& metadata, const std::string& comment = "");
void SaveImageMetadata(const ImageMetadata& metadata, const std::filesystem::path& path);

}  // namespace limbus
