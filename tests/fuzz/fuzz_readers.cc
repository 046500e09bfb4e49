// libFuzzer harnesses for every reader of untrusted bytes (issue 14). One
// source, compiled once, one binary per reader: each binary's own one-line
// source names its reader (limbus_fuzz::kTarget, tests/fuzz/CMakeLists.txt).
// A reader may refuse its input only with the errors limbus documents
// (InputError and its kinds for bad input, DiskPipelineError for an image
// the method cannot handle); anything else -- a crash, a sanitizer report,
// another exception, a leak, a slow input -- is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <netcdf.h>
#include <netcdf_mem.h>

#include "io/goes_netcdf.h"  // private: the in-memory entries
#include "io/himawari_hsd.h"
#include "io/seviri_native.h"
#include "limbus/common/errors.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/hrit.h"
#include "limbus/io/image_file.h"
#include "limbus/io/metadata.h"
#include "limbus/io/target_observations.h"
#include "limbus/simulation/disk_simulator.h"

namespace limbus_fuzz {
extern const char* const kTarget;  // the reader this binary fuzzes, from its own source
}  // namespace limbus_fuzz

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
  if (!h.data_function.empty()) limbus::ParseImageDataFunction(h).ValueFallsWithCount();
  if (h.file_type == 128) limbus::ParseSeviriPrologue(f).PositionEcefM(0.0);
  if (h.has_structure && static_cast<long long>(h.columns) * h.lines <= (1 << 20)) limbus::UnpackHritPixels(f);
}

// netCDF: the input chooses the contents of a file that libnetcdf writes in
// memory (CDF-5: every type ABI uses): which variables exist, their types and
// shapes, every attribute's type and value (NaN, infinities, zeros, wrong
// signs), the pixel values; then the ABI reader reads it. The bytes of the
// format itself are libnetcdf's and HDF5's to parse, and fuzzing them finds
// their allocations sized from header counts (two kept as regression seeds,
// read in Release by tests/io/goes_netcdf_test.cc); this harness fuzzes what
// limbus does with whatever a netCDF file may hold.
class Choices {
 public:
  Choices(const std::uint8_t* data, size_t size) : data_(data), size_(size) {}
  unsigned U8() { return at_ < size_ ? data_[at_++] : 0u; }
  bool Flag() { return (U8() & 1) != 0; }
  double Number() {  // a plausible value or any bit pattern
    const unsigned how = U8() % 4;
    if (how == 3) {
      std::uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = (bits << 8) | U8();
      double v;
      std::memcpy(&v, &bits, 8);
      return v;
    }
    const double base[3] = {5.6e-5, 6378137.0, 35786023.0};
    return base[how] * (static_cast<double>(U8()) - 64.0) / 64.0;
  }
  std::string Text() {
    std::string t;
    for (unsigned n = U8() % 24; n > 0; --n) t += static_cast<char>(U8());
    return t;
  }

 private:
  const std::uint8_t* data_;
  size_t size_, at_ = 0;
};

void PutNumberAttribute(int nc, int var, const char* name, Choices& c) {
  const double v = c.Number();
  switch (c.U8() % 4) {
    case 0:
      nc_put_att_double(nc, var, name, NC_DOUBLE, 1, &v);
      break;
    case 1: {
      const float f = static_cast<float>(v);
      nc_put_att_float(nc, var, name, NC_FLOAT, 1, &f);
      break;
    }
    case 2: {
      const short sv = static_cast<short>(c.U8() * 7 - 600);
      nc_put_att_short(nc, var, name, NC_SHORT, 1, &sv);
      break;
    }
    default: {
      const std::string t = c.Text();
      nc_put_att_text(nc, var, name, t.size(), t.data());
    }
  }
}

void FuzzNetcdf(const std::uint8_t* data, size_t size) {
  Choices c(data, size);
  int nc = 0;
  if (nc_create_mem("fuzz.nc", NC_64BIT_DATA, 4096, &nc) != NC_NOERR) return;
  int dy = 0, dx = 0, dz = 0;
  const size_t ny = 1 + c.U8() % 48, nx = 1 + c.U8() % 48;
  nc_def_dim(nc, "y", ny, &dy);
  nc_def_dim(nc, "x", nx, &dx);
  nc_def_dim(nc, "z", 1 + c.U8() % 3, &dz);
  const nc_type types[] = {NC_SHORT, NC_USHORT, NC_INT, NC_FLOAT, NC_DOUBLE, NC_BYTE, NC_UBYTE, NC_CHAR, NC_INT64};
  const auto pick_type = [&] { return types[c.U8() % 9]; };
  const auto def = [&](const char* name, int shape) {  // 0 scalar, 1 (y), 2 (x), 3 (y, x), 4 (x, y), 5 (y, x, z)
    const int dims[3] = {shape == 2 || shape == 4 ? dx : dy, shape == 4 ? dy : dx, dz};
    const int ndims[6] = {0, 1, 1, 2, 2, 3};
    int var = -1;
    nc_def_var(nc, name, pick_type(), ndims[shape], dims, &var);
    return var;
  };
  std::vector<int> vars;
  const char* names[] = {"Rad", "CMI", "DQF", "x", "y", "goes_imager_projection", "band_wavelength", "band_id", "t"};
  const int usual_shape[] = {3, 3, 3, 2, 1, 0, 0, 0, 0};
  for (int k = 0; k < 9; ++k) {
    const unsigned how = c.U8() % 8;
    if (how == 0) continue;  // absent
    const int var = def(names[k], how == 1 ? static_cast<int>(c.U8() % 6) : usual_shape[k]);
    if (var < 0) continue;
    vars.push_back(var);
    for (const char* att : {"scale_factor", "add_offset", "_FillValue", "perspective_point_height", "semi_major_axis",
                            "semi_minor_axis", "longitude_of_projection_origin"})
      if (c.Flag()) PutNumberAttribute(nc, var, att, c);
    for (const char* att : {"_Unsigned", "sweep_angle_axis"}) {
      if (!c.Flag()) continue;
      const std::string t = c.Flag() ? (c.Flag() ? "true" : "x") : c.Text();
      nc_put_att_text(nc, var, att, t.size(), t.data());
    }
  }
  if (c.Flag()) {
    const std::string t = c.Flag() ? "2017-09-28T12:00:00.5Z" : c.Text();
    nc_put_att_text(nc, NC_GLOBAL, "time_coverage_start", t.size(), t.data());
  }
  if (nc_enddef(nc) != NC_NOERR) {
    nc_close(nc);
    return;
  }
  for (int var : vars) {  // values: a ramp, a constant, or bytes of the input
    int ndims = 0;
    nc_inq_varndims(nc, var, &ndims);
    std::vector<int> dims(static_cast<size_t>(ndims));
    nc_inq_vardimid(nc, var, dims.data());
    size_t count = 1;
    for (int d : dims) {
      size_t n = 0;
      nc_inq_dimlen(nc, d, &n);
      count *= n;
    }
    std::vector<double> values(count);
    const unsigned how = c.U8() % 3;
    for (size_t i = 0; i < count; ++i)
      values[i] = how == 0 ? static_cast<double>(i) : how == 1 ? c.Number() : static_cast<double>(c.U8());
    nc_put_var_double(nc, var, values.data());  // out-of-range values: NC_ERANGE, the rest written
  }
  NC_memio memio{};
  if (nc_close_memio(nc, &memio) != NC_NOERR) return;
  std::vector<unsigned char> bytes(static_cast<unsigned char*>(memio.memory),
                                   static_cast<unsigned char*>(memio.memory) + memio.size);
  std::free(memio.memory);
  limbus::internal::ReadGoesNetcdfMemory(std::move(bytes), "fuzz.nc");
}

// SEVIRI native: the fuzzed bytes are the secondary product header (the first
// 1440) and the line records (the rest), around a fixed main header and the
// real Meteosat-9 prologue as the 15_DATA_HEADER (its parser has the hrit
// harness); the reader then lays out and checks the records.
void FuzzSeviriNative(const std::uint8_t* data, size_t size) {
  static const std::vector<unsigned char> prologue = [] {
    std::ifstream in(std::string(LIMBUS_SOURCE_DIR) +
                         "/tests/data/realdata/H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__",
                     std::ios::binary);
    std::vector<unsigned char> b{std::istreambuf_iterator<char>(in), {}};
    const std::size_t header = b.size() < 8 ? 0
                                            : (std::size_t{b[4]} << 24) | (std::size_t{b[5]} << 16) |
                                                  (std::size_t{b[6]} << 8) | std::size_t{b[7]};
    return std::vector<unsigned char>(b.begin() + static_cast<std::ptrdiff_t>(std::min(header, b.size())), b.end());
  }();
  const std::string start = "FormatName                  : NATIVE";
  std::vector<unsigned char> file(start.begin(), start.end());
  file.resize(3674, ' ');
  const std::size_t secondary = std::min<std::size_t>(size, 1440);
  file.insert(file.end(), data, data + secondary);
  file.resize(3674 + 1440, ' ');
  file.resize(file.size() + 38, 0);
  file.push_back(1);
  file.insert(file.end(), prologue.begin(), prologue.end());
  file.resize(file.size() + 19786, 0);
  file.insert(file.end(), data + secondary, data + size);
  limbus::internal::ReadSeviriNativeMemory(file, "fuzz.nat", "");
}

void Fuzz(const std::uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string target = limbus_fuzz::kTarget;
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
  } else if (target == "seviri_native") {
    FuzzSeviriNative(data, size);
  } else if (target == "hsd") {
    limbus::internal::ReadHimawariHsdMemory({data, data + size}, "fuzz.DAT");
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
