// Private: the HRIT segments of one image, stacked, with derived metadata.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "limbus/geometry/sensor_model.h"
#include "limbus/io/hrit.h"
#include "limbus/io/image_input.h"

namespace limbus::internal {

// `channel`: the channel's segments among the files (EUMETSAT "IR_108", "HRV";
// JMA "B11"); empty: the files must hold one channel's.
ImageInput ReadHritImage(const std::vector<std::filesystem::path>& paths, const std::string& channel = "");

// Shared with the SEVIRI native reader. From a Level 1.5 header: the Earth
// model, the sub-satellite longitude at 42164 km, and the actual orbit as a
// note (m->utc must be set), each with its navigation source.
void ApplySeviriLevel15Header(const SeviriPrologue& prologue, ImageMetadata* m, ImageInput* out);
// TypeOfEarthModel 1: COFF and LOFF moved by 1.5 km, half a VIS/IR pixel (1.5 HRV
// pixels with `hrv`), and a note; returns
// the words for the sensor's navigation source, empty when nothing was moved.
std::string ApplyHalfPixelOffset(const SeviriPrologue& prologue, bool hrv, CgmsParameters* p, ImageInput* out);

}  // namespace limbus::internal
