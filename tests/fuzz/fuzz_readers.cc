// libFuzzer harnesses for every reader of untrusted bytes (issue 14). One
// source, one binary per reader, chosen by LIMBUS_FUZZ_TARGET at compile
// time. A reader may refuse its input only with the errors limbus documents
// (InputError and its kinds for bad input, DiskPipelineError for an image
// the method cannot handle); anything else -- a crash, a sanitizer report,
// another exception, a leak, a slow input -- is a finding.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "io/goes_netcdf.h"  // private: the in-memory entry
#include "limbus/common/errors.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/hrit.h"
#include "limbus/io/image_file.h"
#include "limbus/io/metadata.h"
#include "limbus/io/target_observations.h"
#include "limbus/simulation/disk_simulator.h"

namespace {

using limbus::DiskPipelineError;
using limbus::InputError;

// The image path: decode, then the disk method with metadata drawn from the
// input's first bytes (a frame camera looking at a GEO disk of any size).
void FuzzImage(const std::uint8_t* data, size_t size) {
  if (size < 4) return;
  const std::vector<unsigned char> bytes(data + 4, data + size);
  const cv::Mat image = limbus::DecodeGreyImage(bytes, "fuzz.png");
  if (static_cast<long long>(image.cols) * image.rows > 512 * 512) return;  // keep executions in milliseconds
  std::ostringstream meta;
  meta << R"({"format": "limbus-image-metadata", "version": 1, "image": {"width_px": )" << image.cols
       << R"(, "height_px": )" << image.rows << R"(, "band": ")" << ((data[0] & 1) ? "visible" : "infrared")
       << R"(", "utc": "2024-03-20T12:00:00Z"}, "sensor": {"model": "frame", "focal_length_px": )"
       << 20 + 10 * static_cast<int>(data[1]) << R"(, "principal_point_px": [)" << (image.cols - 1) / 2.0 << ", "
       << (image.rows - 1) / 2.0 << R"(]}, "satellite": {"subsatellite_lon_deg": )" << static_cast<int>(data[2])
       << R"(, "distance_m": 42164000, "attitude": {"roll_arcsec": )" << 20 * (static_cast<int>(data[3]) - 128)
       << "}}}";
  const limbus::ImageMetadata m = limbus::ParseImageMetadata(meta.str(), "fuzz.meta.json");
  limbus::RunDiskPipeline(image, m);
}

// HRIT bytes: headers, then what a segment or a prologue gives.
void FuzzHrit(const std::uint8_t* data, size_t size) {
  const limbus::HritFile f = limbus::ParseHrit({data, data + size}, "fuzz.hrit");
  const limbus::HritHeader& h = f.header;
  (void)h.ImageKey();
  if (!h.data_function.empty()) limbus::ParseJmaDataFunction(h).ValueFallsWithCount();
  if (h.file_type == 128) limbus::ParseSeviriPrologue(f).PositionEcefM(0.0);
  if (h.has_structure && static_cast<long long>(h.columns) * h.lines <= (1 << 20)) limbus::UnpackHritPixels(f);
}

// netCDF bytes in the classic formats (CDF-1, -2, -5: libnetcdf's own
// parser), then the ABI reader on whatever libnetcdf accepts. netCDF-4 bytes
// go to HDF5's parser, which is HDF5's to fuzz, not limbus's; the reader
// sees both through the same nc_ calls, and CDF-5 has every type ABI uses.
void FuzzNetcdf(const std::uint8_t* data, size_t size) {
  if (size < 4 || std::memcmp(data, "CDF", 3) != 0) return;
  limbus::internal::ReadGoesNetcdfMemory({data, data + size}, "fuzz.nc");
}

void Fuzz(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string target = LIMBUS_FUZZ_TARGET;
  if (target == "metadata") {
    limbus::ParseImageMetadata(text, "fuzz.meta.json");
  } else if (target == "scenario") {
    limbus::ParseDiskScenario(text, "fuzz.scenario.json", "/nonexistent-limbus-fuzz");
  } else if (target == "observations") {
    limbus::ParseTargetObservations(text, "fuzz.obs.json");
  } else if (target == "disk_report") {
    limbus::CorrectionTextLines(limbus::ParseDiskReport(text, "fuzz.report.json"));
  } else if (target == "target_report") {
    limbus::ParseTargetReport(text, "fuzz.report.json");
  } else if (target == "points_csv") {
    std::istringstream in(text);
    limbus::ParsePointsCsv(in, "fuzz.csv");
  } else if (target == "image") {
    FuzzImage(data, size);
  } else if (target == "hrit") {
    FuzzHrit(data, size);
  } else if (target == "netcdf") {
    FuzzNetcdf(data, size);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  try {
    Fuzz(data, size);
  } catch (const InputError&) {
  } catch (const DiskPipelineError&) {
  }
  return 0;
}
