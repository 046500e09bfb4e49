#include "io/himawari_hsd.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "io/byte_cursor.h"
#include "io/bzip2.h"
#include "io/number_text.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/geometry/sensor_model.h"
#include "limbus/io/limits.h"

namespace limbus::internal {
namespace {

constexpr double kMjdOfUnixEpoch = 40587.0;  // 1970-01-01 as a modified Julian date
constexpr int kBlocks = 11;

// What limbus uses of one segment file's header blocks (the guide's field names in comments).
struct HsdFile {
  std::string source;
  std::vector<unsigned char> bytes;
  // Block 1, basic information.
  std::string satellite, area;  // "Himawari-8", "FLDK"
  int timeline = 0;             // observation timeline, HHMM
  double start_mjd = 0, end_mjd = 0;
  std::uint64_t header_length = 0, data_length = 0;
  // Block 2, data information.
  int bits = 0, columns = 0, lines = 0, compression = 0;
  // Block 3, projection information.
  double sub_lon_deg = 0, cfac = 0, lfac = 0, coff = 0, loff = 0, distance_km = 0, req_km = 0, rpol_km = 0;
  // Block 5, calibration information.
  int band = 0, valid_bits = 0;
  double wavelength_um = 0, gain = 0, offset = 0;
  std::uint16_t error_count = 0, outside_count = 0;
  // Block 7, segment information.
  int segments = 0, segment = 0, first_line = 0;
  // Block 8, navigation correction: the rotation and shift records, as JMA applied them.
  double rotation_microrad = 0;
  int shift_records = 0;
  // Block 9, observation times: (line, MJD).
  std::vector<std::pair<int, double>> line_times;
};

std::string Trimmed(std::string s) {
  s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

[[noreturn]] void Fail(const HsdFile& f, const std::string& what) { throw InputError(f.source + ": " + what); }

void ParseBasic(ByteCursor& c, HsdFile* f) {
  c.Skip(2);  // the total number of header blocks, checked with block 1's opening
  c.Skip(1);  // byte order, set on the cursor
  f->satellite = Trimmed(c.Text(16));
  c.Skip(16);  // processing centre
  f->area = Trimmed(c.Text(4));
  c.Skip(2);
  f->timeline = static_cast<int>(c.Unsigned(2));
  f->start_mjd = c.Float64(), f->end_mjd = c.Float64();
  c.Skip(8);  // file creation time
  f->header_length = c.Unsigned(4), f->data_length = c.Unsigned(4);
}

void ParseData(ByteCursor& c, HsdFile* f) {
  f->bits = static_cast<int>(c.Unsigned(2));
  f->columns = static_cast<int>(c.Unsigned(2));
  f->lines = static_cast<int>(c.Unsigned(2));
  f->compression = static_cast<int>(c.Unsigned(1));
}

void ParseProjection(ByteCursor& c, HsdFile* f) {
  f->sub_lon_deg = c.Float64();
  f->cfac = static_cast<double>(c.Unsigned(4)), f->lfac = static_cast<double>(c.Unsigned(4));
  f->coff = static_cast<double>(c.Float32()), f->loff = static_cast<double>(c.Float32());
  f->distance_km = c.Float64(), f->req_km = c.Float64(), f->rpol_km = c.Float64();
}

void ParseCalibration(ByteCursor& c, HsdFile* f) {
  f->band = static_cast<int>(c.Unsigned(2));
  f->wavelength_um = c.Float64();
  f->valid_bits = static_cast<int>(c.Unsigned(2));
  f->error_count = static_cast<std::uint16_t>(c.Unsigned(2));
  f->outside_count = static_cast<std::uint16_t>(c.Unsigned(2));
  f->gain = c.Float64(), f->offset = c.Float64();
}

void ParseSegment(ByteCursor& c, HsdFile* f) {
  f->segments = static_cast<int>(c.Unsigned(1));
  f->segment = static_cast<int>(c.Unsigned(1));
  f->first_line = static_cast<int>(c.Unsigned(2));
}

void ParseNavigationCorrection(ByteCursor& c, HsdFile* f) {
  c.Skip(8);  // the centre of rotation, column and line
  f->rotation_microrad = c.Float64();
  f->shift_records = static_cast<int>(c.Unsigned(2));
  c.Skip(static_cast<std::size_t>(f->shift_records) * 10);  // line, column shift, line shift: each checked in
}

void ParseTimes(ByteCursor& c, HsdFile* f) {
  const auto n = static_cast<int>(c.Unsigned(2));
  for (int i = 0; i < n; ++i) {
    const auto line = static_cast<int>(c.Unsigned(2));
    f->line_times.emplace_back(line, c.Float64());
  }
}

// Blocks 1-11 in order, each within its own length and the header's.
void ParseBlocks(HsdFile* f, bool little) {
  std::size_t at = 0;
  for (int number = 1; number <= kBlocks; ++number) {
    const std::string where = "header block " + std::to_string(number);
    ByteCursor head(f->bytes, at, f->bytes.size(), f->source, where);
    if (little) head.SetLittleEndian();
    const auto got = static_cast<int>(head.Unsigned(1));
    if (got != number) Fail(*f, where + ": found block number " + std::to_string(got) + " (truncated or corrupt file)");
    const std::uint64_t length = head.Unsigned(number == 10 ? 4 : 2);  // block 10's length has 4 bytes
    const std::size_t opening = number == 10 ? 5 : 3;
    if (length < opening || length > f->bytes.size() - at)
      Fail(*f, where + ": length " + std::to_string(length) + " bytes at byte " + std::to_string(at) +
                   ", but the file has " + std::to_string(f->bytes.size() - at) + " bytes from there");
    ByteCursor c(f->bytes, at + opening, at + static_cast<std::size_t>(length), f->source, where);
    if (little) c.SetLittleEndian();
    switch (number) {
      case 1:
        ParseBasic(c, f);
        break;
      case 2:
        ParseData(c, f);
        break;
      case 3:
        ParseProjection(c, f);
        break;
      case 5:
        ParseCalibration(c, f);
        break;
      case 7:
        ParseSegment(c, f);
        break;
      case 8:
        ParseNavigationCorrection(c, f);
        break;
      case 9:
        ParseTimes(c, f);
        break;
      default:
        break;  // navigation (the actual orbit), inter-calibration, error information, spare
    }
    at += static_cast<std::size_t>(length);
  }
  if (at != f->header_length)
    Fail(*f, "header block 1: total header length " + std::to_string(f->header_length) + ", but its blocks end at " +
                 std::to_string(at));
}

// The ranges a valid segment holds (the guide's, and what navigation needs).
void CheckFields(const HsdFile& f) {
  if (f.bits != 16) Fail(f, "header block 2: " + std::to_string(f.bits) + " bits per pixel, expected 16");
  if (f.compression != 0)
    Fail(f, "header block 2: compression flag " + std::to_string(f.compression) + ", expected 0 (not compressed)");
  if (f.columns < 1 || f.lines < 1)
    Fail(f, "header block 2: " + std::to_string(f.columns) + " columns and " + std::to_string(f.lines) +
                " lines, expected 1 or more");
  const std::uint64_t need = 2ull * static_cast<std::uint64_t>(f.columns) * static_cast<std::uint64_t>(f.lines);
  if (f.data_length != need)
    Fail(f, "header block 1: total data length " + std::to_string(f.data_length) + " bytes, expected " +
                std::to_string(need) + " for " + std::to_string(f.columns) + " x " + std::to_string(f.lines) +
                " 16-bit pixels");
  if (f.header_length + f.data_length > f.bytes.size())
    Fail(f, "the file is " + std::to_string(f.bytes.size()) + " bytes, but its header and data take " +
                std::to_string(f.header_length + f.data_length) + " (truncated)");
  if (!(f.cfac > 0 && f.lfac > 0 && std::isfinite(f.coff) && std::isfinite(f.loff)))
    Fail(f, "header block 3: CFAC, LFAC must be > 0 and COFF, LOFF finite");
  if (!(f.distance_km > 4e4 && f.distance_km < 4.5e4 && f.req_km > 6e3 && f.req_km < 7e3 && f.rpol_km > 6e3 &&
        f.rpol_km <= f.req_km))
    Fail(f,
         "header block 3: distance from the Earth's centre, equatorial and polar radii must be a geostationary "
         "orbit's (40000-45000 km) and an Earth's (6000-7000 km, polar <= equatorial)");
  if (!(std::fabs(f.sub_lon_deg) <= 180.0)) Fail(f, "header block 3: sub_lon must be in [-180, 180] deg");
  if (f.band < 1 || f.band > 16) Fail(f, "header block 5: band number " + std::to_string(f.band) + ", expected 1-16");
  if (f.valid_bits < 1 || f.valid_bits > 16)
    Fail(f, "header block 5: valid bits per pixel " + std::to_string(f.valid_bits) + ", expected 1-16");
  if (f.segments < 1 || f.segment < 1 || f.segment > f.segments || f.first_line < 1)
    Fail(f, "header block 7: segment " + std::to_string(f.segment) + " of " + std::to_string(f.segments) +
                ", first line " + std::to_string(f.first_line) + ": expected 1 <= segment <= segments, line >= 1");
  if (!(f.start_mjd > 50000 && f.start_mjd < 80000 && f.end_mjd >= f.start_mjd && f.end_mjd - f.start_mjd < 1))
    Fail(f,
         "header block 1: observation start and end times must be modified Julian dates 50000-80000, the end "
         "within a day after the start");
}

HsdFile ParseHsd(std::vector<unsigned char> bytes, const std::string& source) {
  HsdFile f;
  f.source = source;
  f.bytes = std::move(bytes);
  if (f.bytes.size() >= 3 && f.bytes[0] == 'B' && f.bytes[1] == 'Z' && f.bytes[2] == 'h')
    f.bytes = Bunzip2(f.bytes, f.source);
  if (!LooksLikeHimawariHsd(f.bytes.data(), f.bytes.size()))
    Fail(f, "header block 1: not Himawari Standard Data (block number 1 of 282 bytes, 11 blocks)");
  ParseBlocks(&f, f.bytes[5] == 0);
  CheckFields(f);
  return f;
}

HsdFile ReadFile(const std::filesystem::path& path) {
  return ParseHsd(ReadBinaryFile(path, "Himawari Standard Data file", kMaxSegmentBytes), path.string());
}

double UnixSecondsOfMjd(double mjd) { return (mjd - kMjdOfUnixEpoch) * 86400.0; }

// The given segments of one image, north to south, without a gap between them.
void CheckOneImage(const std::vector<HsdFile>& s) {
  const HsdFile& a = s.front();
  for (std::size_t i = 1; i < s.size(); ++i) {
    const HsdFile& b = s[i];
    if (b.band != a.band || b.timeline != a.timeline || std::floor(b.start_mjd) != std::floor(a.start_mjd) ||
        b.satellite != a.satellite || b.area != a.area)
      throw InputError("mixed images in one call: " + a.source + " is " + a.satellite + " band " +
                       std::to_string(a.band) + " " + a.area + " " + std::to_string(a.timeline) + ", " + b.source +
                       " is " + b.satellite + " band " + std::to_string(b.band) + " " + b.area + " " +
                       std::to_string(b.timeline) + ": give the segments of one image");
    if (b.columns != a.columns || b.cfac != a.cfac || b.lfac != a.lfac || b.coff != a.coff || b.loff != a.loff ||
        b.sub_lon_deg != a.sub_lon_deg)
      throw InputError(b.source + ": header blocks 2-3: columns, CFAC, LFAC, COFF, LOFF or sub_lon differ from " +
                       a.source + "'s: not segments of one image");
    if (b.segment == s[i - 1].segment)
      throw InputError(b.source + ": segment " + std::to_string(b.segment) + " given twice (also " + s[i - 1].source +
                       ")");
    if (b.first_line != s[i - 1].first_line + s[i - 1].lines)
      throw InputError(b.source + ": header block 7: first line " + std::to_string(b.first_line) + ", but " +
                       s[i - 1].source + " ends at line " + std::to_string(s[i - 1].first_line + s[i - 1].lines - 1) +
                       ": a segment between them is missing");
  }
}

// The counts as an image with the disk brighter than space: where the
// calibration's gain is negative (the infrared bands: counts fall as the
// radiance rises) as (2^valid_bits - 1) - count; the error and outside-scan
// counts, and counts beyond the valid bits, 0.
cv::Mat Pixels(const std::vector<HsdFile>& segments, int height, ImageInput* out) {
  const HsdFile& a = segments.front();
  cv::Mat image(height, a.columns, CV_16UC1);
  const auto max_count = static_cast<std::uint16_t>((1u << a.valid_bits) - 1u);
  const bool turned = a.gain < 0.0;
  long long invalid = 0;
  int row = 0;
  for (const HsdFile& s : segments) {
    const unsigned char* data = s.bytes.data() + s.header_length;
    const bool little = s.bytes[5] == 0;
    for (int r = 0; r < s.lines; ++r, ++row) {
      auto* dst = image.ptr<std::uint16_t>(row);
      for (int m = 0; m < s.columns; ++m) {
        const std::size_t k =
            2 * (static_cast<std::size_t>(r) * static_cast<std::size_t>(s.columns) + static_cast<std::size_t>(m));
        const auto count = static_cast<std::uint16_t>(little ? data[k] | data[k + 1] << 8 : data[k] << 8 | data[k + 1]);
        const bool valid = count != s.error_count && count != s.outside_count && count <= max_count;
        invalid += !valid;
        dst[m] = !valid ? 0 : turned ? static_cast<std::uint16_t>(max_count - count) : count;
      }
    }
  }
  out->notes.push_back(std::string("counts as read") +
                       (turned ? ", turned round as " + std::to_string(max_count) +
                                     " - count (block 5's gain is negative: the counts fall as the radiance rises)"
                               : "") +
                       "; " + std::to_string(invalid) +
                       " pixels of error, outside-scan or out-of-range counts set to 0");
  return image;
}

void SetNavigation(const std::vector<HsdFile>& segments, ImageMetadata* m, ImageInput* out) {
  const HsdFile& a = segments.front();
  const std::string blocks = "Himawari Standard Data header block ";
  m->body = BodyEllipsoid(a.req_km * 1000.0, a.rpol_km * 1000.0, "Himawari Standard Data block 3");
  m->satellite = SatelliteState::FromSubsatellitePoint(RadFromDeg(a.sub_lon_deg), a.distance_km * 1000.0);
  out->navigation.push_back({"satellite.subsatellite_lon_deg", Fixed(a.sub_lon_deg, 4), blocks + "3 sub_lon"});
  out->navigation.push_back({"satellite.distance_m", Fixed(a.distance_km * 1000.0, 0),
                             blocks + "3 distance from the Earth's centre (the image is rectified to it)"});
  out->navigation.push_back({"body", Fixed(a.req_km * 1000.0, 1) + " / " + Fixed(a.rpol_km * 1000.0, 1) + " m",
                             blocks + "3 equatorial and polar radii"});
  CgmsParameters p;
  p.coff = a.coff - 1.0;
  p.loff = a.loff - a.first_line;
  p.cfac = a.cfac, p.lfac = a.lfac, p.sweep = Sweep::kY;
  m->sensor = std::make_shared<CgmsGeosSensor>(p);
  out->navigation.push_back(
      {"sensor",
       "cfac " + Fixed(a.cfac, 0) + ", lfac " + Fixed(a.lfac, 0) + ", coff " + Fixed(p.coff, 2) + ", loff " +
           Fixed(p.loff, 2) + " (0-based)",
       blocks + "3 (COFF - 1; LOFF - block 7's first line " + std::to_string(a.first_line) +
           "); sweep y (CGMS 03); limbus's Himawari Standard Data reader, lines and columns counted from 1 as "
           "CGMS 4.4.4 defines them"});
  if (a.rotation_microrad != 0.0 || a.shift_records > 0)
    out->notes.push_back("header block 8: JMA's navigation correction (rotation " + Fixed(a.rotation_microrad, 3) +
                         " microrad, " + std::to_string(a.shift_records) +
                         " shift records) is applied in the data already; not used again");
}

void SetTimeAndNames(const std::vector<HsdFile>& segments, ImageMetadata* m, ImageInput* out) {
  const HsdFile& a = segments.front();
  double first = 1e300, last = -1e300;
  for (const HsdFile& s : segments)
    for (const auto& [line, mjd] : s.line_times)
      if (mjd > 50000) first = std::min(first, mjd), last = std::max(last, mjd);
  const bool lines = first <= last;
  const double mid = lines ? 0.5 * (first + last) : 0.5 * (a.start_mjd + segments.back().end_mjd);
  m->utc = UtcTime::FromUnixSeconds(UnixSecondsOfMjd(mid));
  out->navigation.push_back({"image.utc", m->utc.ToIso8601(),
                             lines ? "mid-scan of header block 9 (observation times of lines)"
                                   : "mid-scan of header block 1 (observation start and end)"});
  const double day_mjd = std::floor(a.start_mjd);
  out->slot_utc =
      UtcTime::FromUnixSeconds(UnixSecondsOfMjd(day_mjd) + 3600.0 * (a.timeline / 100) + 60.0 * (a.timeline % 100));
  char band[8];
  std::snprintf(band, sizeof band, "B%02d", a.band);
  out->channel = band;
  out->platform = a.satellite;
  out->instrument = "AHI";
  m->band = a.band <= 6 ? Band::kVisible : Band::kInfrared;
  out->navigation.push_back({"image.band", ToString(m->band),
                             "Himawari Standard Data header block 5 band " + std::to_string(a.band) + " (" +
                                 Fixed(a.wavelength_um, 2) + " um; bands 1-6 reflected sunlight)"});
}

}  // namespace

bool LooksLikeHimawariHsd(const unsigned char* head, std::size_t n) {
  if (n < 6 || head[0] != 1) return false;
  const bool little = head[5] == 0, big = head[5] == 1;
  const unsigned length = little ? head[1] | head[2] << 8 : head[1] << 8 | head[2];
  const unsigned count = little ? head[3] | head[4] << 8 : head[3] << 8 | head[4];
  return (little || big) && length == 282 && count == kBlocks;
}

namespace {

ImageInput Assemble(std::vector<HsdFile> segments) {
  std::sort(segments.begin(), segments.end(), [](const auto& a, const auto& b) { return a.first_line < b.first_line; });
  CheckOneImage(segments);
  long long height = 0;
  for (const HsdFile& s : segments) height += s.lines;
  if (static_cast<unsigned long long>(height) * static_cast<unsigned long long>(segments.front().columns) >
      kMaxImagePixels)
    throw InputError(segments.front().source + ": the segments hold more than " + std::to_string(kMaxImagePixels) +
                     " pixels");
  ImageInput out;
  out.container = ImageFormat::kHimawariHsd;
  out.format = "Himawari Standard Data";
  for (const HsdFile& s : segments) out.files.push_back(s.source);
  ImageMetadata m;
  m.source = segments.front().source;
  m.width_px = segments.front().columns;
  m.height_px = static_cast<int>(height);
  SetTimeAndNames(segments, &m, &out);
  SetNavigation(segments, &m, &out);
  out.image = Pixels(segments, m.height_px, &out);
  out.metadata = std::move(m);
  return out;
}

}  // namespace

ImageInput ReadHimawariHsd(const std::vector<std::filesystem::path>& files, const ReadOptions& options) {
  std::vector<HsdFile> segments;
  std::vector<std::string> bands;
  for (const auto& f : files) {
    HsdFile s = ReadFile(f);
    char band[8];
    std::snprintf(band, sizeof band, "B%02d", s.band);
    if (std::find(bands.begin(), bands.end(), band) == bands.end()) bands.push_back(band);
    if (options.channel.empty() || options.channel == band) segments.push_back(std::move(s));
  }
  if (segments.empty()) {
    std::string found;
    for (const auto& b : bands) found += (found.empty() ? "" : ", ") + b;
    throw InputError("--channel " + options.channel + ": no segment of that band among the files (they hold " + found +
                     ")");
  }
  const std::size_t aside = files.size() - segments.size();
  ImageInput in = Assemble(std::move(segments));
  if (aside > 0)
    in.notes.push_back(std::to_string(aside) + " segments of other bands set aside: --channel " + options.channel);
  return in;
}

ImageInput ReadHimawariHsdMemory(std::vector<unsigned char> bytes, const std::string& source) {
  std::vector<HsdFile> one;
  one.push_back(ParseHsd(std::move(bytes), source));
  return Assemble(std::move(one));
}

}  // namespace limbus::internal
