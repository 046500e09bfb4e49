#include "limbus/io/hrit.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

#include "io/byte_cursor.h"
#include "io/bzip2.h"
#include "limbus/common/errors.h"
#include "limbus/io/limits.h"

namespace limbus {
namespace {

using internal::ByteCursor;
using internal::CdsUnixSeconds;

constexpr double kMjdUnixDays = 40587.0;  // MJD of 1970-01-01

// "KEY:=VALUE" items separated by '\r' (JMA's text records), or by "\r\n".
std::vector<std::pair<std::string, std::string>> KeyValues(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, '\r')) {
    item.erase(0, item.find_first_not_of('\n'));
    const auto eq = item.find(":=");
    if (eq != std::string::npos) out.emplace_back(item.substr(0, eq), item.substr(eq + 2));
  }
  return out;
}

double ParseNumber(const std::string& text, const std::string& source, const std::string& where) {
  double v = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  while (first < last && *first == ' ') ++first;
  if (first < last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || !std::isfinite(v))
    throw InputError(source + ": " + where + ": expected a number, got \"" + text + "\"");
  return v;
}

// JMA's per-line text records: "LINE:=n\rCOFF:=..\rLOFF:=.." (130) and "LINE:=n\rTIME:=mjd" (131).
void ParseJmaLineRecords(int type, const std::string& text, HritHeader* h) {
  const std::string where = "header record " + std::to_string(type);
  int line = 0;
  for (const auto& [key, value] : KeyValues(text)) {
    const double v = ParseNumber(value, h->source, where + " " + key);
    if (key == "LINE") {
      if (!(v >= 0.0 && v <= 1e6 && v == std::floor(v)))
        throw InputError(h->source + ": " + where + ": LINE must be a line number, 0 to 1000000, got " + value);
      line = static_cast<int>(v);
      if (type == 130) h->compensation.push_back({line, 0.0, 0.0});
    } else if (type == 131 && key == "TIME") {
      h->line_times.push_back({line, (v - kMjdUnixDays) * 86400.0});
    } else if (type == 130 && !h->compensation.empty() && (key == "COFF" || key == "LOFF")) {
      (key == "COFF" ? h->compensation.back().coff : h->compensation.back().loff) = v;
    }
  }
}

HritAgency AgencyFromAnnotation(const std::string& annotation, const std::string& source) {
  if (annotation.rfind("H-000-", 0) == 0 || annotation.rfind("L-000-", 0) == 0) return HritAgency::kEumetsat;
  if (annotation.rfind("IMG_", 0) == 0) return HritAgency::kJma;
  throw InputError(source + ": unknown agency: annotation (header record 4) \"" + annotation +
                   "\" follows neither EUMETSAT's naming (H-000-... or L-000-...) nor JMA's (IMG_...); limbus "
                   "decodes HRIT/LRIT from these two agencies only");
}

void ParseSegmentRecord(ByteCursor& c, std::size_t body, HritHeader* h) {
  if (!h->agency)
    throw InputError(h->source + ": header record 128 comes before the annotation (record 4) that names the agency");
  const std::size_t expected = *h->agency == HritAgency::kJma ? 4 : 10;
  if (body != expected)
    throw InputError(h->source + ": header record 128 is " + std::to_string(body + 3) + " bytes; " +
                     ToString(*h->agency) + "'s segment identification is " + std::to_string(expected + 3));
  h->has_segment = true;
  if (*h->agency == HritAgency::kJma) {
    h->segment = static_cast<int>(c.Unsigned(1));
    h->segment_last = static_cast<int>(c.Unsigned(1));
    h->first_line = static_cast<int>(c.Unsigned(2));
  } else {
    h->spacecraft_id = static_cast<int>(c.Unsigned(2));
    h->channel_id = static_cast<int>(c.Unsigned(1));
    h->segment = static_cast<int>(c.Unsigned(2));
    h->segment_first = static_cast<int>(c.Unsigned(2));
    h->segment_last = static_cast<int>(c.Unsigned(2));
    c.Skip(1);
  }
}

void ParseNavigationRecord(ByteCursor& c, HritHeader* h) {
  h->has_navigation = true;
  std::string name = c.Text(32);
  name.erase(std::find(name.begin(), name.end(), '\0'), name.end());
  while (!name.empty() && name.back() == ' ') name.pop_back();
  h->projection = name;
  h->cfac = c.Int32();
  h->lfac = c.Int32();
  h->coff = c.Int32();
  h->loff = c.Int32();
  if (name.rfind("GEOS(", 0) != 0 || name.back() != ')')
    throw InputError(h->source + ": header record 2: projection \"" + name +
                     "\" is not the geostationary GEOS(lon) limbus navigates");
  h->projection_lon_deg = ParseNumber(name.substr(5, name.size() - 6), h->source, "header record 2 projection");
  // The sidecar's range for the sub-satellite longitude (docs/metadata.md).
  if (!(h->projection_lon_deg >= -180.0 && h->projection_lon_deg <= 360.0))
    throw InputError(h->source + ": header record 2: projection \"" + name + "\": longitude " +
                     name.substr(5, name.size() - 6) + " is outside -180 to 360 deg");
  if (h->cfac == 0 || h->lfac == 0)
    throw InputError(h->source + ": header record 2: CFAC and LFAC must be non-zero, got " + std::to_string(h->cfac) +
                     " and " + std::to_string(h->lfac));
}

// EUMETSAT type 129: per line its number (i32), mean acquisition time (CDS), three quality bytes.
void ParseLineQuality(ByteCursor& c, std::size_t body, HritHeader* h) {
  for (std::size_t n = body / 13; n > 0; --n) {
    const int line = c.Int32();
    const double t = CdsUnixSeconds(c);
    const auto validity = c.Unsigned(1);
    c.Skip(2);
    if (validity != 0 && t > 0.0) h->line_times.push_back({line, t});
  }
}

void ParseRecord(int type, ByteCursor& c, std::size_t body, HritHeader* h) {
  switch (type) {
    case 1:
      h->has_structure = true;
      h->bits_per_pixel = static_cast<int>(c.Unsigned(1));
      h->columns = static_cast<int>(c.Unsigned(2));
      h->lines = static_cast<int>(c.Unsigned(2));
      h->compression = static_cast<int>(c.Unsigned(1));
      break;
    case 2:
      ParseNavigationRecord(c, h);
      break;
    case 3:
      h->data_function = c.Text(body);
      break;
    case 4:
      h->annotation = c.Text(body);
      h->annotation.erase(std::find(h->annotation.begin(), h->annotation.end(), '\0'), h->annotation.end());
      h->agency = AgencyFromAnnotation(h->annotation, h->source);
      break;
    case 5:
      c.Skip(1);  // P-field
      h->time_stamp = UtcTime::FromUnixSeconds(CdsUnixSeconds(c));
      break;
    case 128:
      ParseSegmentRecord(c, body, h);
      break;
    case 129:
      if (h->agency == HritAgency::kEumetsat) ParseLineQuality(c, body, h);
      break;
    case 130:
    case 131:
      if (h->agency == HritAgency::kJma) ParseJmaLineRecords(type, c.Text(body), h);
      break;
    default:
      break;  // records limbus does not use (key, error information, ...)
  }
}

}  // namespace

std::string ToString(HritAgency agency) { return agency == HritAgency::kJma ? "JMA" : "EUMETSAT"; }

std::string MsgPlatform(int id) {
  if (id == 0) return "";
  if (id >= 321 && id <= 324) return "Meteosat-" + std::to_string(id - 313) + " (MSG" + std::to_string(id - 320) + ")";
  return "MSG, spacecraft " + std::to_string(id);
}

std::string HritHeader::ImageKey() const {
  std::string key = annotation;
  if (agency == HritAgency::kEumetsat) {  // fields separated by '-': the sixth (index 4 after "H") is the segment
    std::size_t at = 0;
    for (int field = 0; field < 5 && at != std::string::npos; ++field) at = key.find('-', at + 1);
    const std::size_t end = at == std::string::npos ? at : key.find('-', at + 1);
    if (at != std::string::npos && end != std::string::npos) key.replace(at + 1, end - at - 1, end - at - 1, '*');
  } else if (agency == HritAgency::kJma) {  // IMG_DK01B11_202009201110_010: the last field
    const std::size_t at = key.rfind('_');
    if (at != std::string::npos) key = key.substr(0, at);
  }
  return key;
}

bool LooksLikeHrit(const unsigned char* b, std::size_t size) {
  if (size < 16 || b[0] != 0 || b[1] != 0 || b[2] != 16) return false;  // record type 0 of length 16
  const std::uint32_t header_length =
      (std::uint32_t{b[4]} << 24) | (std::uint32_t{b[5]} << 16) | (std::uint32_t{b[6]} << 8) | std::uint32_t{b[7]};
  return header_length >= 16;
}

HritFile ParseHrit(std::vector<unsigned char> bytes, const std::string& source) {
  HritFile f;
  HritHeader& h = f.header;
  h.source = source;
  if (bytes.size() < 16 || bytes[0] != 0 || bytes[1] != 0 || bytes[2] != 16)
    throw InputError(source + ": not an HRIT/LRIT file (it does not start with a 16-byte primary header, type 0)");
  ByteCursor primary(bytes, 3, 16, source, "primary header");
  h.file_type = static_cast<int>(primary.Unsigned(1));
  h.header_length = static_cast<std::uint32_t>(primary.Unsigned(4));
  h.data_length_bits = primary.Unsigned(8);
  if (h.header_length < 16 || h.header_length > bytes.size())
    throw InputError(source + ": primary header: total header length " + std::to_string(h.header_length) +
                     " bytes is past the end of the " + std::to_string(bytes.size()) + "-byte file");
  std::size_t at = 16;
  while (at < h.header_length) {
    ByteCursor head(bytes, at, h.header_length, source, "header record at byte " + std::to_string(at));
    const int type = static_cast<int>(head.Unsigned(1));
    const auto length = static_cast<std::size_t>(head.Unsigned(2));
    if (length < 3 || at + length > h.header_length)
      throw InputError(source + ": header record " + std::to_string(type) + " at byte " + std::to_string(at) +
                       " has length " + std::to_string(length) + ", which runs past the header's end at byte " +
                       std::to_string(h.header_length));
    ByteCursor body(bytes, at + 3, at + length, source, "header record " + std::to_string(type));
    ParseRecord(type, body, length - 3, &h);
    at += length;
  }
  f.bytes = std::move(bytes);
  return f;
}

HritFile ReadHritFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::vector<unsigned char> bytes = ReadBinaryFile(path, "HRIT file", internal::kMaxSegmentBytes);
  if (bytes.size() >= 3 && bytes[0] == 'B' && bytes[1] == 'Z' && bytes[2] == 'h') {
    // The primary header first: it declares the file's size, which bounds the rest before any is inflated.
    const std::vector<unsigned char> head = internal::Bunzip2Head(bytes, 16);
    std::size_t limit = internal::kMaxSegmentBytes;
    if (head.size() == 16 && head[0] == 0 && head[1] == 0 && head[2] == 16) {
      std::vector<unsigned char> h16(head);
      internal::ByteCursor primary(h16, 4, 16, source, "primary header");
      const std::uint64_t header_bytes = primary.Unsigned(4), data_bits = primary.Unsigned(8);
      const std::uint64_t declared = header_bytes + (data_bits + 7) / 8;
      if (declared > internal::kMaxSegmentBytes)
        throw InputError(source + ": primary header: " + std::to_string(header_bytes) + " header bytes and " +
                         std::to_string(data_bits) + " data bits, more than any HRIT segment holds (limit " +
                         std::to_string(internal::kMaxSegmentBytes) + " bytes)");
      limit = static_cast<std::size_t>(declared);
    }
    bytes = internal::Bunzip2(bytes, source, limit);
  }
  return ParseHrit(std::move(bytes), source);
}

namespace {

// InputError for a segment whose pixels cannot be unpacked: no image
// structure, compressed, an unread bit depth, or data shorter than announced.
void CheckUnpackable(const HritFile& file) {
  const HritHeader& h = file.header;
  if (!h.has_structure || h.columns <= 0 || h.lines <= 0)
    throw InputError(h.source + ": no image structure (header record 1): not an image segment");
  if (h.compression != 0)
    throw InputError(h.source + ": the image data are compressed (header record 1 compression flag " +
                     std::to_string(h.compression) +
                     (h.agency == HritAgency::kEumetsat ? ": EUMETSAT wavelet compression" : "") +
                     "); limbus reads uncompressed segments only: decompress it first with EUMETSAT's Public "
                     "Wavelet Transform Decompression Library (xRITDecompress)");
  if (h.bits_per_pixel < 1 || h.bits_per_pixel > 16)
    throw InputError(h.source + ": header record 1: " + std::to_string(h.bits_per_pixel) +
                     " bits per pixel; limbus reads 1 to 16");
  const std::uint64_t pixels = static_cast<std::uint64_t>(h.columns) * static_cast<std::uint64_t>(h.lines);
  const std::uint64_t bits = pixels * static_cast<std::uint64_t>(h.bits_per_pixel);
  const std::uint64_t available = (file.bytes.size() - h.header_length) * 8ull;
  if (bits > available || bits > h.data_length_bits)
    throw InputError(h.source + ": truncated: " + std::to_string(h.columns) + " x " + std::to_string(h.lines) +
                     " pixels of " + std::to_string(h.bits_per_pixel) + " bits need " + std::to_string(bits / 8) +
                     " bytes of data, the file holds " + std::to_string(available / 8) + " and its header announces " +
                     std::to_string(h.data_length_bits / 8));
}

}  // namespace

cv::Mat UnpackHritPixels(const HritFile& file) {
  CheckUnpackable(file);  // before the allocation a header's size asks for
  cv::Mat counts(file.header.lines, file.header.columns, CV_16UC1);
  UnpackHritPixelsInto(file, &counts);
  return counts;
}

void UnpackHritPixelsInto(const HritFile& file, cv::Mat* counts) {
  CheckUnpackable(file);
  const HritHeader& h = file.header;
  const std::uint64_t pixels = static_cast<std::uint64_t>(h.columns) * static_cast<std::uint64_t>(h.lines);
  const std::uint64_t available = (file.bytes.size() - h.header_length) * 8ull;
  if (counts->rows != h.lines || counts->cols != h.columns || counts->type() != CV_16UC1 || !counts->isContinuous())
    throw std::logic_error(h.source + ": UnpackHritPixelsInto needs a continuous " + std::to_string(h.columns) + " x " +
                           std::to_string(h.lines) + " CV_16UC1 image");
  const unsigned char* data = file.bytes.data() + h.header_length;
  auto* out = counts->ptr<std::uint16_t>();
  if (h.bits_per_pixel == 16) {
    for (std::uint64_t i = 0; i < pixels; ++i)
      out[i] = static_cast<std::uint16_t>((data[2 * i] << 8) | data[2 * i + 1]);
  } else if (h.bits_per_pixel == 8) {
    for (std::uint64_t i = 0; i < pixels; ++i) out[i] = data[i];
  } else {  // a big-endian bit stream, most significant bit first (10-bit SEVIRI)
    internal::UnpackBits(data, available / 8, h.bits_per_pixel, out, pixels);
  }
}

bool ImageDataFunction::ValueFallsWithCount() const {
  if (table.size() < 2) return false;
  const auto last =
      std::find_if(table.rbegin(), table.rend(), [&](const auto& p) { return p.first <= max_valid_count; });
  return last != table.rend() && last->second < table.front().second;
}

ImageDataFunction ParseImageDataFunction(const HritHeader& h) {
  ImageDataFunction f;
  const std::string where = "header record 3 (image data function)";
  for (const auto& [key, value] : KeyValues(h.data_function)) {
    if (key == "_NAME") {
      f.name = value;
    } else if (key == "_UNIT") {
      f.unit = value;
    } else if (!key.empty() && std::all_of(key.begin(), key.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
      const double count = ParseNumber(key, h.source, where);
      if (count > 65535.0)
        throw InputError(h.source + ": " + where + ": count " + key + " is above 65535 (16-bit counts)");
      f.table.emplace_back(static_cast<int>(count), ParseNumber(value, h.source, where + " count " + key));
    }
  }
  if (f.table.size() < 2) throw InputError(h.source + ": " + where + " has fewer than two count:=value pairs");
  std::sort(f.table.begin(), f.table.end());
  for (const auto& [count, value] : f.table)
    if (count < 65535) f.max_valid_count = std::max(f.max_valid_count, count);
  return f;
}

std::optional<Eigen::Vector3d> SeviriPrologue::PositionEcefM(double unix_s) const {
  for (const OrbitPiece& p : orbit) {
    if (unix_s < p.start_unix_s || unix_s >= p.end_unix_s) continue;
    // Chebyshev series on [start, end] mapped to [-1, 1], with half the first
    // coefficient (EUM/MSG/ICD/105's convention: f = sum c_k T_k - c_0 / 2).
    const double u = 2.0 * (unix_s - p.start_unix_s) / (p.end_unix_s - p.start_unix_s) - 1.0;
    auto series = [u](const double* c) {
      double t0 = 1.0, t1 = u, sum = c[0] * t0 + c[1] * t1;
      for (int k = 2; k < 8; ++k) {
        const double t2 = 2.0 * u * t1 - t0;
        sum += c[k] * t2;
        t0 = t1;
        t1 = t2;
      }
      return (sum - 0.5 * c[0]) * 1000.0;
    };
    return Eigen::Vector3d(series(p.x), series(p.y), series(p.z));
  }
  return std::nullopt;
}

std::optional<ImageDataFunction> ImageDataFunctionOf(const HritHeader& h) {
  if (h.data_function.empty()) return std::nullopt;
  const auto pairs = KeyValues(h.data_function);
  const auto is_count = [](const std::string& key) {
    return !key.empty() && std::all_of(key.begin(), key.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  };
  if (std::count_if(pairs.begin(), pairs.end(), [&](const auto& kv) { return is_count(kv.first); }) < 2)
    return std::nullopt;
  return ParseImageDataFunction(h);
}

SeviriHrvCoverage ParseSeviriHrvCoverage(const HritFile& file) {
  const HritHeader& h = file.header;
  if (h.file_type != 129)
    throw InputError(h.source + ": not a SEVIRI epilogue (file type " + std::to_string(h.file_type) +
                     ", expected 129)");
  // 15TrailerVersion (1 byte), then ImageProductionStats: SatelliteId (2),
  // ActualScanningSummary (14), RadiometricBehaviour (12),
  // ReceptionSummaryStats (192), L15ImageValidity (72), ActualL15CoverageVIS_IR
  // (16), ActualL15CoverageHRV (8 x int32).
  constexpr std::size_t kHrvCoverageAt = 1 + 2 + 14 + 12 + 192 + 72 + 16;
  ByteCursor c(file.bytes, h.header_length + kHrvCoverageAt, file.bytes.size(), h.source,
               "SEVIRI epilogue ActualL15CoverageHRV");
  SeviriHrvCoverage v;
  v.source = h.source;
  for (int* field : {&v.lower_south_line, &v.lower_north_line, &v.lower_east_column, &v.lower_west_column,
                     &v.upper_south_line, &v.upper_north_line, &v.upper_east_column, &v.upper_west_column}) {
    *field = static_cast<int>(c.Int32());
    if (*field < 0 || *field > 11136)
      throw InputError(h.source + ": SEVIRI epilogue ActualL15CoverageHRV: " + std::to_string(*field) +
                       " is no line or column of the 11136 x 11136 HRV grid");
  }
  return v;
}

SeviriPrologue ParseSeviriPrologue(const HritFile& file) {
  const HritHeader& h = file.header;
  if (h.file_type != 128)
    throw InputError(h.source + ": not a SEVIRI prologue (file type " + std::to_string(h.file_type) +
                     ", expected 128)");
  return ParseSeviriLevel15Header(file.bytes, h.header_length, file.bytes.size(), h.source);
}

SeviriPrologue ParseSeviriLevel15Header(const std::vector<unsigned char>& bytes, std::size_t base, std::size_t end,
                                        const std::string& source) {
  SeviriPrologue p;
  p.source = source;
  if (base > end || end > bytes.size())
    throw InputError(source + ": the SEVIRI Level 1.5 header lies outside the file");
  ByteCursor c(bytes, base, end, source, "SEVIRI prologue");
  p.satellite_id = static_cast<int>(c.Unsigned(2));
  p.nominal_lon_deg = static_cast<double>(c.Float32());
  c.Skip(1 + 28 + 12);  // status, SatelliteOperations, orbit period
  for (int i = 0; i < 100; ++i) {
    SeviriPrologue::OrbitPiece piece;
    piece.start_unix_s = CdsUnixSeconds(c);
    piece.end_unix_s = CdsUnixSeconds(c);
    for (double* axis : {piece.x, piece.y, piece.z})
      for (int k = 0; k < 8; ++k) axis[k] = c.Float64();
    c.Skip(3 * 64);  // velocities
    if (piece.end_unix_s > piece.start_unix_s && std::isfinite(piece.x[0])) p.orbit.push_back(piece);
  }
  // Attitude (20420), spin rate (8), UTC correlation (59): then PlannedAcquisitionTime.
  c.Skip(20420 + 8 + 59);
  const double cycle = CdsUnixSeconds(c) + static_cast<double>(c.Unsigned(2)) * 1e-6;  // + microseconds
  p.repeat_cycle_start = UtcTime::FromUnixSeconds(cycle);
  // To ProjectionDescription: rest of PlannedAcquisitionTime (22), RadiometerStatus (54),
  // RadiometerSettings (586), RadiometerOperations (30), CelestialBodiesPosition (326042), RelationToImage (16).
  c.Skip(2 + 20 + 54 + 586 + 30 + 326042 + 16 + 1);
  p.projection_lon_deg = static_cast<double>(c.Float32());
  // ReferenceGridVIS_IR: NumberOfLines, NumberOfColumns (i32), LineDirGridStep, ColumnDirGridStep (f32 km), GridOrigin.
  p.grid_lines = c.Int32();
  p.grid_columns = c.Int32();
  p.grid_line_step_km = static_cast<double>(c.Float32());
  p.grid_column_step_km = static_cast<double>(c.Float32());
  p.grid_origin = static_cast<int>(c.Unsigned(1));
  // GeometricProcessing closes the prologue: OptAxisDistances (336), EarthModel (type u8, three f64 km), ...
  if (end - base < 17653) throw InputError(source + ": SEVIRI prologue is too short for its geometric processing");
  ByteCursor earth(bytes, end - 17653 + 336, end, source, "SEVIRI prologue EarthModel");
  p.earth_model_type = static_cast<int>(earth.Unsigned(1));
  if (p.earth_model_type != 1 && p.earth_model_type != 2)
    throw InputError(source + ": SEVIRI prologue GeometricProcessing.EarthModel.TypeOfEarthModel is " +
                     std::to_string(p.earth_model_type) +
                     ": expected 1 (image offset 1.5 km from the GEOS grid, before December 2017) or 2");
  p.earth_equatorial_m = earth.Float64() * 1000.0;
  p.earth_polar_m = earth.Float64() * 1000.0;
  if (!(p.earth_equatorial_m > 6.0e6 && p.earth_equatorial_m < 7.0e6 && p.earth_polar_m > 6.0e6 &&
        p.earth_polar_m <= p.earth_equatorial_m) ||
      !std::isfinite(p.projection_lon_deg) || std::fabs(p.projection_lon_deg) > 180.0)
    throw InputError(source + ": SEVIRI prologue: Earth model (" + std::to_string(p.earth_equatorial_m) + ", " +
                     std::to_string(p.earth_polar_m) + " m) or sub-satellite longitude (" +
                     std::to_string(p.projection_lon_deg) + " deg) out of range: not a Level 1.5 prologue?");
  return p;
}

}  // namespace limbus
