// limbus/io/hrit.h -- HRIT/LRIT files (CGMS LRIT/HRIT Global Specification,
// CGMS 03) as JMA and EUMETSAT disseminate them: the headers, the pixels, the
// SEVIRI prologue.
//
// A file is a primary header (type 0: file type, total header length, data
// length in bits) followed by secondary header records (type, 16-bit length
// including the 3-byte record head, body) and the data field. Records used:
//   1 image structure (bits per pixel, columns, lines, compression flag)
//   2 image navigation (projection name "GEOS(lon)", CFAC, LFAC, COFF, LOFF; 1-based)
//   3 image data function (the count -> physical value table, text; any agency)
//   4 annotation (the file name), 5 time stamp (CCSDS CDS, days since 1958)
//   128 segment identification, whose layout depends on the agency:
//       JMA: segment number, segment count (u8 each), first line (u16);
//       EUMETSAT: spacecraft id (u16), channel (u8), segment number, planned
//       first and last segment (u16 each), data representation (u8)
//   129 (EUMETSAT) line quality: per line its number, mean acquisition time, flags
//   130 (JMA) image compensation: COFF and LOFF per line, text
//   131 (JMA) observation time per line (MJD), text
// The agency is read from the annotation's naming convention (EUMETSAT's
// "H-000-..."/"L-000-...", JMA's "IMG_...") and the type 128 record must have
// that agency's length: nothing is decoded by guess. References:
// EUMETSAT EUM/MSG/SPE/057 (MSG LRIT/HRIT mission specific implementation),
// EUM/MSG/ICD/105 (MSG Level 1.5 image data format); JMA "JMA HRIT Mission
// Specific Implementation" (MTSAT/Himawari).
//
// Every read is bounds checked: a truncated file, a record running past the
// header or a header past the file is an InputError naming the file, the
// record and the byte offset. tests/fuzz/fuzz_readers.cc fuzzes ParseHrit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/geometry/utc_time.h"

namespace limbus {

enum class HritAgency { kJma, kEumetsat };
std::string ToString(HritAgency agency);
// The MSG satellite of EUMETSAT's spacecraft id (record 128, the prologue's
// SatelliteId): 321 "Meteosat-8 (MSG1)" ... 324 "Meteosat-11 (MSG4)";
// "MSG, spacecraft N" for another id, "" for 0 (none given).
std::string MsgPlatform(int spacecraft_id);

struct HritLineTime {
  int line = 0;         // 1-based line of the full-disk grid
  double unix_s = 0.0;  // seconds since 1970-01-01T00:00:00Z
};

struct HritCompensation {  // JMA type 130: navigation offsets of one line (1-based)
  int line = 0;
  double coff = 0.0, loff = 0.0;
};

struct HritHeader {
  std::string source;  // the file, for messages
  int file_type = 0;   // 0 image data, 128 prologue, 129 epilogue
  std::uint32_t header_length = 0;
  std::uint64_t data_length_bits = 0;
  // type 1
  bool has_structure = false;
  int bits_per_pixel = 0, columns = 0, lines = 0, compression = 0;
  // type 2 (values as in the file: COFF and LOFF 1-based)
  bool has_navigation = false;
  std::string projection;  // e.g. "GEOS(140.70)"
  double projection_lon_deg = 0.0;
  std::int32_t cfac = 0, lfac = 0, coff = 0, loff = 0;
  std::string data_function;          // type 3, '\r' separated
  std::string annotation;             // type 4
  std::optional<UtcTime> time_stamp;  // type 5
  std::optional<HritAgency> agency;   // nullopt only for a file without annotation
  // type 128
  bool has_segment = false;
  int segment = 0, segment_first = 1, segment_last = 0;  // planned segments segment_first..segment_last
  int first_line = 0;                                    // JMA: first full-disk line (1-based) of this segment
  int spacecraft_id = 0, channel_id = 0;                 // EUMETSAT
  std::vector<HritLineTime> line_times;                  // 129 (EUMETSAT) or 131 (JMA)
  std::vector<HritCompensation> compensation;            // 130 (JMA)

  // Annotation with the segment field blanked: equal for all segments of one image.
  std::string ImageKey() const;
};

struct HritFile {
  HritHeader header;
  std::vector<unsigned char> bytes;  // the whole (decompressed) file
};

// True when the bytes start like an HRIT/LRIT file (a type-0 record of length 16).
bool LooksLikeHrit(const unsigned char* bytes, std::size_t size);
// Headers of an HRIT file in memory; InputError naming `source` otherwise.
HritFile ParseHrit(std::vector<unsigned char> bytes, const std::string& source);
// The same from a file; bzip2-compressed files (JMA's .bz2) are read directly.
HritFile ReadHritFile(const std::filesystem::path& path);
// The counts as stored (CV_16UC1, lines x columns), 8-, 10-, 12- or 16-bit;
// InputError for a compressed data field (EUMETSAT's wavelet segments) or a short one.
cv::Mat UnpackHritPixels(const HritFile& file);
// The same into `counts`: lines x columns, CV_16UC1, continuous (a row range
// of a wider image is), so that segments go straight into the image.
void UnpackHritPixelsInto(const HritFile& file, cv::Mat* counts);

// Header record 3, the image data function (CGMS LRIT/HRIT Global
// Specification; JMA fills it for every image, relayed missions may): a
// count -> value table, its name and unit.
struct ImageDataFunction {
  std::string name, unit;                     // e.g. "INFRARED", "KELVIN"
  std::vector<std::pair<int, double>> table;  // ascending counts
  int max_valid_count = 0;                    // largest count below the error count 65535
  bool ValueFallsWithCount() const;           // infrared: counts fall as temperature rises
};
ImageDataFunction ParseImageDataFunction(const HritHeader& header);
// The same, or nullopt where record 3 is absent or holds no count:=value table.
std::optional<ImageDataFunction> ImageDataFunctionOf(const HritHeader& header);

// What limbus uses from a SEVIRI prologue (file type 128; EUM/MSG/ICD/105
// sections 1.2-1.6, no version byte in the HRIT prologue).
struct SeviriPrologue {
  std::string source;
  int satellite_id = 0;             // 321 Meteosat-8, 322 Meteosat-9, 323 Meteosat-10, 324 Meteosat-11
  double nominal_lon_deg = 0.0;     // SatelliteDefinition.NominalLongitude
  double projection_lon_deg = 0.0;  // ProjectionDescription.LongitudeOfSSP: the rectified image's GEOS(lon)
  UtcTime repeat_cycle_start;       // PlannedAcquisitionTime.TrueRepeatCycleStart
  double earth_equatorial_m = 0.0, earth_polar_m = 0.0;  // GeometricProcessing.EarthModel
  // EarthModel.TypeOfEarthModel: 1 in images processed before December 2017,
  // which lie 1.5 km (half a VIS/IR pixel) north and west of the nominal GEOS
  // grid; 2 once EUMETSAT corrected that (MSG Level 1.5 Image Data Format
  // Description, EUM/MSG/ICD/105, section 3.1.4.2).
  int earth_model_type = 0;
  bool HasHalfPixelOffset() const { return earth_model_type == 1; }
  // ImageDescription.ReferenceGridVIS_IR: 3712 x 3712, steps about 3.0004 km at
  // the sub-satellite point, origin 2 = south-east (line 1 south, column 1 east).
  int grid_lines = 0, grid_columns = 0, grid_origin = -1;
  double grid_line_step_km = 0.0, grid_column_step_km = 0.0;
  struct OrbitPiece {
    double start_unix_s = 0.0, end_unix_s = 0.0;
    double x[8] = {}, y[8] = {}, z[8] = {};  // Chebyshev coefficients, km
  };
  std::vector<OrbitPiece> orbit;
  // The satellite's actual ECEF position (m) from the orbit polynomial at `unix_s`;
  // nullopt when no polynomial covers that time.
  std::optional<Eigen::Vector3d> PositionEcefM(double unix_s) const;
};
SeviriPrologue ParseSeviriPrologue(const HritFile& file);

// SEVIRI HRV's two windows, from the epilogue (file type 129; EUM/MSG/ICD/105,
// 15TRAILER ImageProductionStats.ActualL15CoverageHRV): lines counted from 1
// at the south, columns from 1 at the east of the 11136 x 11136 HRV grid.
struct SeviriHrvCoverage {
  std::string source;
  int lower_south_line = 0, lower_north_line = 0, lower_east_column = 0, lower_west_column = 0;
  int upper_south_line = 0, upper_north_line = 0, upper_east_column = 0, upper_west_column = 0;
};
SeviriHrvCoverage ParseSeviriHrvCoverage(const HritFile& epilogue);
// The same records from bytes [begin, end): begin just after the 15HeaderVersion
// byte (the HRIT prologue has none), end where GeometricProcessing ends (the
// HRIT prologue's end; before IMPFConfiguration in a native file).
SeviriPrologue ParseSeviriLevel15Header(const std::vector<unsigned char>& bytes, std::size_t begin, std::size_t end,
                                        const std::string& source);

}  // namespace limbus
