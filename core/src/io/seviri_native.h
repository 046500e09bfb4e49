// Private: MSG SEVIRI Level 1.5 native format (.nat), VIS/IR channels.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "limbus/io/image_input.h"

namespace limbus::internal {

// True when the first bytes are the native format's ASCII archive header.
bool LooksLikeSeviriNative(const unsigned char* head, std::size_t n);

// One VIS/IR channel (`channel`: "IR_108" when empty) of a native file, with
// the navigation from its header. InputError naming the file and the field
// for anything this reader does not read (HRV, a grid origin other than
// south-east) or that contradicts the layout its header states. With
// options.wanted only those pixels are unpacked (ImageInput::wanted_only).
ImageInput ReadSeviriNative(const std::filesystem::path& path, const ReadOptions& options);
// The same from bytes in memory (the fuzz harness); `source` names them in errors.
ImageInput ReadSeviriNativeMemory(const std::vector<unsigned char>& bytes, const std::string& source,
                                  const std::string& channel);

}  // namespace limbus::internal
