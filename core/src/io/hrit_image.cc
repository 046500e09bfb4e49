// The HRIT segments of one image stacked in line order, with the metadata
// their headers (and a SEVIRI prologue) give.
#include "io/hrit_image.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "io/number_text.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/io/hrit.h"
#include "limbus/io/limits.h"

namespace limbus::internal {
namespace {

// CGMS LRIT/HRIT Global Specification (CGMS 03), section 4.4.3.2: the
// normalized geostationary projection's Earth model and satellite distance.
constexpr double kCgmsEquatorialRadiusM = 6378169.0;
constexpr double kCgmsPolarRadiusM = 6356583.8;
constexpr double kCgmsSatelliteDistanceM = 42164000.0;

constexpr int kHrvChannel = 12;  // SEVIRI's high-resolution visible channel (record 128)

struct Segment {
  HritFile file;
  long long start_row = 0;  // first row relative to the row of scan angle y = 0
};

// The row (0-based, within the segment) of y = 0: EUMETSAT's LOFF is per
// segment, JMA's is the full disk's with the segment's first line in record 128.
long long RowOfY0(const HritHeader& h) {
  if (h.agency == HritAgency::kJma) return static_cast<long long>(h.loff) - h.first_line;
  return static_cast<long long>(h.loff) - 1;
}

void CheckSegmentHeaders(const HritHeader& h) {
  if (!h.has_structure) throw InputError(h.source + ": no image structure record (type 1)");
  if (!h.has_navigation) throw InputError(h.source + ": no image navigation record (type 2): nothing to navigate by");
  if (!h.agency) throw InputError(h.source + ": no annotation record (type 4): the agency is unknown");
  if (!h.has_segment) throw InputError(h.source + ": no segment identification record (type 128)");
  if (h.agency == HritAgency::kJma && h.first_line < 1)
    throw InputError(h.source + ": header record 128: first line " + std::to_string(h.first_line) +
                     ", expected 1 or more");
  const std::uint64_t pixels =
      static_cast<std::uint64_t>(std::max(h.columns, 0)) * static_cast<std::uint64_t>(std::max(h.lines, 0));
  if (pixels > kMaxImagePixels)
    throw InputError(h.source + ": header record 1: " + std::to_string(h.columns) + " x " + std::to_string(h.lines) +
                     " pixels, more than limbus reads in an image (" + std::to_string(kMaxImagePixels) + ")");
}

// EUMETSAT's file names: H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__;
// the third field names the disseminating mission, the seventh the image time.
std::vector<std::string> NameFieldsBy(const std::string& annotation, char separator) {
  std::vector<std::string> fields;
  std::stringstream in(annotation);
  for (std::string field; std::getline(in, field, separator);) fields.push_back(field);
  return fields;
}

std::vector<std::string> NameFields(const std::string& annotation) { return NameFieldsBy(annotation, '-'); }

// The slot a segment's name files it under: EUMETSAT's seventh field
// ("201010111400", the repeat cycle start), JMA's third ("202009201110");
// nullopt when the name has none.
std::optional<UtcTime> SlotOf(const HritHeader& h) {
  const auto fields = h.agency == HritAgency::kJma ? NameFieldsBy(h.annotation, '_') : NameFields(h.annotation);
  const size_t at = h.agency == HritAgency::kJma ? 2 : 6;
  if (fields.size() <= at) return std::nullopt;
  const std::string& t = fields[at];
  if (t.size() != 12 || t.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  try {
    return UtcTime::Parse(t.substr(0, 4) + "-" + t.substr(4, 2) + "-" + t.substr(6, 2) + "T" + t.substr(8, 2) + ":" +
                          t.substr(10, 2) + ":00Z");
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// The imager: SEVIRI on an MSG spacecraft, AHI for JMA's bands B01-B16 (MTSAT's are VIS, IR1-IR4).
std::string InstrumentOf(const HritHeader& h, const std::string& platform, const std::string& channel) {
  if (h.agency == HritAgency::kJma)
    return channel.size() == 3 && channel[0] == 'B' && std::isdigit(static_cast<unsigned char>(channel[1])) ? "AHI"
                                                                                                            : "";
  return platform.rfind("Meteosat-", 0) == 0 ? "SEVIRI" : "";
}

// The channel a segment holds, from its name: EUMETSAT's fifth field
// ("IR_108___" -> "IR_108"), JMA's band ("IMG_DK01B11_..." -> "B11").
std::string ChannelOf(const HritHeader& h) {
  if (h.agency == HritAgency::kJma) {
    const auto fields = NameFieldsBy(h.annotation, '_');
    return fields.size() >= 2 && fields[1].size() > 4 ? fields[1].substr(4) : "";
  }
  const auto fields = NameFields(h.annotation);
  if (fields.size() < 8) return "";
  std::string c = fields[4];
  c.erase(c.find_last_not_of('_') + 1);
  return c;
}

void CheckSameImage(const HritHeader& a, const HritHeader& b) {
  auto fail = [&](const std::string& what, const std::string& va, const std::string& vb) {
    const bool channels = ChannelOf(a) != ChannelOf(b);
    const auto fa = NameFields(a.annotation), fb = NameFields(b.annotation);
    const bool slots = fa.size() >= 8 && fb.size() >= 8 && fa[6] != fb[6];
    throw InputError("mixed images in one call: " + a.source + " and " + b.source + " differ in " + what + " (" + va +
                     " and " + vb + "); give the segments of one image" +
                     (channels ? " (--channel " + ChannelOf(a) + " chooses one channel's among them)" : "") +
                     (slots ? "; they are of two slots (" + fa[6] + ", " + fb[6] +
                                  "): limbus batch FOLDER runs each image of a folder"
                            : ""));
  };
  if (a.agency != b.agency) fail("agency", ToString(*a.agency), ToString(*b.agency));
  if (a.ImageKey() != b.ImageKey()) fail("annotation", a.annotation, b.annotation);
  if (a.projection != b.projection) fail("projection", a.projection, b.projection);
  if (a.columns != b.columns) fail("columns", std::to_string(a.columns), std::to_string(b.columns));
  if (a.bits_per_pixel != b.bits_per_pixel)
    fail("bits per pixel", std::to_string(a.bits_per_pixel), std::to_string(b.bits_per_pixel));
  if (a.cfac != b.cfac || a.lfac != b.lfac || a.coff != b.coff)
    fail("CFAC/LFAC/COFF", std::to_string(a.cfac) + "/" + std::to_string(a.lfac) + "/" + std::to_string(a.coff),
         std::to_string(b.cfac) + "/" + std::to_string(b.lfac) + "/" + std::to_string(b.coff));
  if (a.data_function != b.data_function) fail("data function (record 3)", "one table", "another");
  if (a.spacecraft_id != b.spacecraft_id || a.channel_id != b.channel_id)
    fail("record 128's spacecraft and channel",
         std::to_string(a.spacecraft_id) + " channel " + std::to_string(a.channel_id),
         std::to_string(b.spacecraft_id) + " channel " + std::to_string(b.channel_id));
}

// Sorted by line, contiguous, no segment twice; InputError naming the gap otherwise.
void OrderSegments(std::vector<Segment>* segments) {
  for (Segment& s : *segments) s.start_row = -RowOfY0(s.file.header);
  std::sort(segments->begin(), segments->end(),
            [](const Segment& a, const Segment& b) { return a.start_row < b.start_row; });
  for (std::size_t i = 1; i < segments->size(); ++i) {
    const HritHeader& prev = (*segments)[i - 1].file.header;
    const HritHeader& next = (*segments)[i].file.header;
    const long long expected = (*segments)[i - 1].start_row + prev.lines;
    if ((*segments)[i].start_row == (*segments)[i - 1].start_row)
      throw InputError("segment " + std::to_string(next.segment) + " is given twice: " + prev.source + " and " +
                       next.source);
    if ((*segments)[i].start_row < expected)
      throw InputError(prev.source + " (segment " + std::to_string(prev.segment) + ") and " + next.source +
                       " (segment " + std::to_string(next.segment) + ") overlap by " +
                       std::to_string(expected - (*segments)[i].start_row) +
                       " lines (record 2's LOFF): give segments of one image, each once");
    if ((*segments)[i].start_row != expected) {
      std::string missing;
      for (int k = std::min(prev.segment, next.segment) + 1; k < std::max(prev.segment, next.segment); ++k)
        missing += (missing.empty() ? "" : ", ") + std::to_string(k);
      throw InputError("segment" + std::string(missing.find(',') == std::string::npos ? " " : "s ") +
                       (missing.empty() ? "?" : missing) + " missing between " + prev.source + " (segment " +
                       std::to_string(prev.segment) + ") and " + next.source + " (segment " +
                       std::to_string(next.segment) + "): give " +
                       (missing.find(',') == std::string::npos ? "it" : "them") +
                       ", or process the two parts separately");
    }
  }
}

// EUMETSAT's prologue (`kind` "PRO______") or epilogue ("EPI______") beside a
// segment: the same name with channel "_________" and that in the segment's place.
std::optional<std::filesystem::path> CompanionPath(const std::filesystem::path& segment, const char* kind) {
  std::string name = segment.filename().string();
  std::vector<std::string> fields;
  std::stringstream in(name);
  for (std::string f; std::getline(in, f, '-');) fields.push_back(f);
  if (fields.size() != 8) return std::nullopt;
  fields[4] = "_________";
  fields[5] = kind;
  std::string joined;
  for (std::size_t i = 0; i < fields.size(); ++i) joined += (i ? "-" : "") + fields[i];
  const auto path = segment.parent_path() / joined;
  return std::filesystem::exists(path) ? std::optional(path) : std::nullopt;
}

// JMA's files must carry record 3 (a table the band comes from); other
// agencies' may, and where it holds a table it is used the same way.
std::optional<ImageDataFunction> DataFunctionOf(const HritHeader& h) {
  if (h.agency == HritAgency::kJma) return ParseImageDataFunction(h);
  return ImageDataFunctionOf(h);
}

// Counts to a disk-brighter-than-space image: where record 3 says the value
// falls as the count rises (infrared, as JMA's and some relayed missions'
// counts do), whatever the agency, the counts are turned round.
void ApplyBrightness(const HritHeader& h, cv::Mat* counts, ImageInput* out) {
  const std::optional<ImageDataFunction> function = DataFunctionOf(h);
  if (!function) return;
  const ImageDataFunction& f = *function;
  const bool falls = f.ValueFallsWithCount();
  const auto max_valid = static_cast<std::uint16_t>(f.max_valid_count);
  long long invalid = 0;
  for (int r = 0; r < counts->rows; ++r) {
    auto* o = counts->ptr<std::uint16_t>(r);
    for (int c = 0; c < counts->cols; ++c) {
      const std::uint16_t in = o[c];
      const bool valid = in <= max_valid;
      invalid += valid ? 0 : 1;
      o[c] = !valid ? 0 : falls ? static_cast<std::uint16_t>(max_valid - in) : in;
    }
  }
  if (invalid > 0)
    out->notes.push_back(h.source + ": " + std::to_string(invalid) +
                         " pixels above the data function's last valid count " + std::to_string(f.max_valid_count) +
                         " (error or outside the scan) set to 0");
}

void AddDataFunctionNote(const HritHeader& h, ImageInput* out) {
  const std::optional<ImageDataFunction> function = DataFunctionOf(h);
  if (!function) return;
  const ImageDataFunction& f = *function;
  out->notes.push_back(
      "data function (record 3): " + f.name + " in " + f.unit + ", counts 0-" + std::to_string(f.max_valid_count) +
      (f.ValueFallsWithCount() ? "; the value falls as the count rises (infrared: warm is low), so "
                                 "the image is " +
                                     std::to_string(f.max_valid_count) + " - count (disk brighter than space)"
                               : "; counts used as they are"));
}

void AddJmaCompensationNotes(const std::vector<Segment>& segments, ImageInput* out) {
  double worst = 0.0;
  bool any = false;
  for (const Segment& s : segments)
    for (const HritCompensation& c : s.file.header.compensation) {
      any = true;
      worst = std::max({worst, std::fabs(c.coff - s.file.header.coff), std::fabs(c.loff - s.file.header.loff)});
    }
  if (!any)
    out->notes.push_back("no JMA image compensation record (type 130): COFF and LOFF of record 2 used for every line");
  else if (worst < 1e-6)
    out->notes.push_back(
        "JMA image compensation (record 130) equals record 2's COFF and LOFF on every line: "
        "nothing to apply");
  else
    out->notes.push_back("JMA image compensation (record 130) differs from record 2 by up to " + Fixed(worst, 3) +
                         " px and is NOT applied (limbus's sensor model has one COFF/LOFF per image): navigation "
                         "errors of that size are expected");
}

// The middle of the scan from the line times: those before 1977 (the first
// geostationary imager; unset lines hold zeros) are left out with a note; one
// after 2100, or times spread over more than an hour (no full disk takes
// that long: segments of different images), are errors naming the file.
std::optional<double> MidScanTime(const std::vector<Segment>& segments, const char* record, ImageInput* out) {
  constexpr double kEarliestUnixS = 220924800.0, kLatestUnixS = 4102444800.0;  // 1977-01-01, 2100-01-01
  double first = HUGE_VAL, last = -HUGE_VAL;
  const HritHeader* first_in = nullptr;
  const HritHeader* last_in = nullptr;
  long long unset = 0;
  for (const Segment& s : segments)
    for (const HritLineTime& t : s.file.header.line_times) {
      if (!(t.unix_s >= kEarliestUnixS)) {
        ++unset;
        continue;
      }
      if (t.unix_s > kLatestUnixS)
        throw InputError(s.file.header.source + ": " + record + ": line " + std::to_string(t.line) +
                         "'s time is after 2100-01-01: not a time of this image");
      if (t.unix_s < first) first = t.unix_s, first_in = &s.file.header;
      if (t.unix_s > last) last = t.unix_s, last_in = &s.file.header;
    }
  if (unset > 0)
    out->notes.push_back(std::to_string(unset) + " line times before 1977 in " + record + " (unset) left out");
  if (!(first <= last)) return std::nullopt;
  if (last - first > 3600.0)
    throw InputError(last_in->source + ": " + record + ": the line times span " + Fixed((last - first) / 3600.0, 1) +
                     " h, from " + UtcTime::FromUnixSeconds(first).ToIso8601() + " (" + first_in->source + ") to " +
                     UtcTime::FromUnixSeconds(last).ToIso8601() +
                     ": a full disk takes under an hour; segments of "
                     "different images?");
  return 0.5 * (first + last);
}

void SetTime(const std::vector<Segment>& segments, ImageMetadata* m, ImageInput* out) {
  const HritHeader& h = segments.front().file.header;
  const char* record = h.agency == HritAgency::kJma ? "record 131 (observation time per line)"
                                                    : "record 129 (line mean acquisition times)";
  if (const auto mid = MidScanTime(segments, record, out)) {
    m->utc = UtcTime::FromUnixSeconds(*mid);
    out->navigation.push_back({"image.utc", m->utc.ToIso8601(), std::string("mid-scan of ") + record});
  } else if (h.time_stamp) {
    m->utc = *h.time_stamp;
    out->navigation.push_back({"image.utc", m->utc.ToIso8601(), "time stamp (record 5): no line times in the file"});
  } else {
    throw InputError(h.source + ": no time in the headers (neither line times nor a time stamp, record 5)");
  }
}

void SetSatellite(const HritHeader& h, const std::optional<SeviriPrologue>& prologue, ImageMetadata* m,
                  ImageInput* out) {
  if (prologue) {
    if (std::fabs(prologue->projection_lon_deg - h.projection_lon_deg) > 1e-3)
      out->notes.push_back("the prologue's sub-satellite longitude " + Fixed(prologue->projection_lon_deg, 3) +
                           " deg differs from " + h.projection + ": the prologue's is used");
    ApplySeviriLevel15Header(*prologue, m, out);
    return;
  }
  m->body = BodyEllipsoid(kCgmsEquatorialRadiusM, kCgmsPolarRadiusM, "CGMS");
  m->satellite = SatelliteState::FromSubsatellitePoint(RadFromDeg(h.projection_lon_deg), kCgmsSatelliteDistanceM);
  out->navigation.push_back({"satellite.subsatellite_lon_deg", Fixed(h.projection_lon_deg, 4),
                             "navigation record 2 projection " + h.projection});
  out->navigation.push_back({"satellite.distance_m", Fixed(kCgmsSatelliteDistanceM, 0),
                             "CGMS normalized geostationary projection (the image is rectified to it)"});
  out->navigation.push_back(
      {"body", Fixed(m->body.equatorial_radius_m(), 1) + " / " + Fixed(m->body.polar_radius_m(), 1) + " m",
       "CGMS LRIT/HRIT Global Specification 4.4.3.2 (the files carry none)"});
  if (h.agency == HritAgency::kEumetsat)
    out->notes.push_back(
        "no SEVIRI prologue given or found beside the segments: projection longitude from record 2, "
        "Earth model from the CGMS specification");
}

}  // namespace

void ApplySeviriLevel15Header(const SeviriPrologue& prologue, ImageMetadata* m, ImageInput* out) {
  const double lon_deg = prologue.projection_lon_deg;
  m->body = BodyEllipsoid(prologue.earth_equatorial_m, prologue.earth_polar_m, "SEVIRI L1.5 Earth model");
  m->satellite = SatelliteState::FromSubsatellitePoint(RadFromDeg(lon_deg), kCgmsSatelliteDistanceM);
  out->navigation.push_back({"satellite.subsatellite_lon_deg", Fixed(lon_deg, 4),
                             "SEVIRI prologue ProjectionDescription.LongitudeOfSSP (" + prologue.source + ")"});
  out->navigation.push_back({"satellite.distance_m", Fixed(kCgmsSatelliteDistanceM, 0),
                             "CGMS normalized geostationary projection (the image is rectified to it)"});
  out->navigation.push_back(
      {"body", Fixed(m->body.equatorial_radius_m(), 1) + " / " + Fixed(m->body.polar_radius_m(), 1) + " m",
       "SEVIRI prologue GeometricProcessing.EarthModel"});
  const auto actual = prologue.PositionEcefM(m->utc.UnixSeconds());
  if (!actual) {
    out->notes.push_back("the prologue's orbit polynomial does not cover the image time");
    return;
  }
  out->actual_satellite_ecef_m = *actual;
  const double r = actual->norm();
  out->notes.push_back("actual satellite position from the prologue's orbit polynomial: lon " +
                       Fixed(DegFromRad(std::atan2(actual->y(), actual->x())), 3) + " deg, lat " +
                       Fixed(DegFromRad(std::asin(actual->z() / r)), 3) + " deg, " + Fixed(r / 1000.0, 3) +
                       " km from the centre; not used for the reference ellipse: a Level 1.5 image is rectified to "
                       "the nominal view from " +
                       Fixed(lon_deg, 1) + " deg and 42164 km (EUM/MSG/ICD/105)");
}

std::string ApplyHalfPixelOffset(const SeviriPrologue& prologue, bool hrv, CgmsParameters* p, ImageInput* out) {
  if (!prologue.HasHalfPixelOffset()) return "";
  // The pixels lie 1.5 km north and west of the GEOS grid the navigation
  // describes, so the ground each pixel sees is half a pixel south and east:
  // COFF and LOFF move by half a pixel against the directions of CFAC and LFAC.
  // 1.5 km is half a VIS/IR pixel: one and a half of HRV's (channel 12, a third of the step).
  const double shift_px = hrv ? 1.5 : 0.5;
  p->coff -= std::copysign(shift_px, p->cfac);
  p->loff -= std::copysign(shift_px, p->lfac);
  out->notes.push_back(
      "SEVIRI prologue EarthModel.TypeOfEarthModel 1 (processed before December 2017): the image lies 1.5 km "
      "north and west of the nominal GEOS grid (EUM/MSG/ICD/105 section 3.1.4.2); COFF and LOFF moved by half a "
      "VIS/IR pixel to match");
  return hrv ? "; 1.5 HRV pixels added for the prologue's TypeOfEarthModel 1"
             : "; half a pixel added for the prologue's TypeOfEarthModel 1";
}

namespace {

ImageMetadata BuildMetadata(const std::vector<Segment>& segments, const std::optional<SeviriPrologue>& prologue,
                            int height, ImageInput* out) {
  const HritHeader& h = segments.front().file.header;
  ImageMetadata m;
  m.source = h.source;
  m.width_px = h.columns;
  m.height_px = height;
  if (const std::optional<ImageDataFunction> f = DataFunctionOf(h); f && !f->name.empty()) {
    m.band = f->name == "VISIBLE" ? Band::kVisible : Band::kInfrared;
    out->navigation.push_back({"image.band", ToString(m.band), "data function (record 3) _NAME"});
  } else {
    const bool reflected = (h.channel_id >= 1 && h.channel_id <= 3) || h.channel_id == kHrvChannel;
    m.band = reflected ? Band::kVisible : Band::kInfrared;
    out->navigation.push_back({"image.band", ToString(m.band),
                               "segment record 128 channel " + std::to_string(h.channel_id) +
                                   " (1-3 VIS0.6, VIS0.8, NIR1.6 and 12 HRV: reflected sunlight)"});
  }
  SetTime(segments, &m, out);
  CgmsParameters p;
  p.coff = h.coff - 1.0;
  p.loff = static_cast<double>(-segments.front().start_row);
  p.cfac = h.cfac;
  p.lfac = h.lfac;
  p.sweep = Sweep::kY;
  const std::string offset_from = prologue ? ApplyHalfPixelOffset(*prologue, h.channel_id == kHrvChannel, &p, out) : "";
  m.sensor = std::make_shared<CgmsGeosSensor>(p);
  out->navigation.push_back(
      {"sensor",
       "cfac " + std::to_string(h.cfac) + ", lfac " + std::to_string(h.lfac) + ", coff " + Fixed(p.coff, 1) +
           ", loff " + Fixed(p.loff, 1) + " (0-based)",
       std::string("navigation record 2 (COFF - 1; LOFF ") +
           (h.agency == HritAgency::kJma ? "- first line of record 128" : "- 1 of the first segment") + ")" +
           offset_from + "; sweep y (CGMS 03); limbus's " + ToString(*h.agency) +
           " HRIT reader, lines and columns counted alike as CGMS 4.4.4 defines them" +
           (h.agency == HritAgency::kJma ? " (satpy 0.39's ahi_hrit puts each row one line north: docs/formats.md)"
                                         : "")});
  SetSatellite(h, prologue, &m, out);
  return m;
}

// HRV lines lie in two windows of their own east columns (EUM/MSG/ICD/105):
// record 2's COFF of a segment places it in its window, so a set of segments
// that lies in one window is navigated as any other channel. A segment across
// the windows' boundary would need two COFFs: refused, saying where.
void CheckHrvWindows(const std::vector<Segment>& segments, const SeviriHrvCoverage& w, ImageInput* out) {
  const auto window_of = [&](int south, int north) -> const char* {
    if (south >= w.lower_south_line && north <= w.lower_north_line) return "lower";
    if (south >= w.upper_south_line && north <= w.upper_north_line) return "upper";
    return nullptr;
  };
  std::string window;
  for (const Segment& s : segments) {
    const HritHeader& h = s.file.header;
    const int south = (h.segment - 1) * h.lines + 1, north = h.segment * h.lines;
    const char* in = window_of(south, north);
    if (!in)
      throw InputError(h.source + ": HRV segment " + std::to_string(h.segment) + " (lines " + std::to_string(south) +
                       "-" + std::to_string(north) + " from the south) lies across the lower window (lines " +
                       std::to_string(w.lower_south_line) + "-" + std::to_string(w.lower_north_line) +
                       ") and the upper (" + std::to_string(w.upper_south_line) + "-" +
                       std::to_string(w.upper_north_line) + ", " + w.source +
                       "): its two parts have different columns, which limbus does not read yet");
    if (!window.empty() && window != in)
      throw InputError(h.source +
                       ": HRV segments from both windows in one call: give the lower window's or the "
                       "upper's");
    window = in;
  }
  const bool lower = window == "lower";
  out->notes.push_back("HRV " + window + " window, columns " +
                       std::to_string(lower ? w.lower_east_column : w.upper_east_column) + "-" +
                       std::to_string(lower ? w.lower_west_column : w.upper_west_column) +
                       " of the 11136-column grid from the east (epilogue ActualL15CoverageHRV, " + w.source +
                       "); record 2's COFF places the segments in it");
}

std::string DisseminatingMission(const std::string& annotation) {
  const auto fields = NameFields(annotation);
  if (fields.size() < 8) return "";
  std::string m = fields[2];
  m.erase(m.find_last_not_of('_') + 1);
  return m;
}

// A set as users give it (dir/*) may hold several channels' segments: with
// `channel` those of that channel are kept, the others set aside with a note.
void SelectChannel(const std::string& channel, std::vector<Segment>* segments, ImageInput* out) {
  std::vector<std::string> found;
  for (const Segment& s : *segments)
    if (const std::string c = ChannelOf(s.file.header); std::find(found.begin(), found.end(), c) == found.end())
      found.push_back(c);
  std::string names;
  for (const auto& c : found) names += (names.empty() ? "" : ", ") + c;
  if (channel.empty()) return;  // several images' segments are then named by CheckSameImage
  const std::size_t before = segments->size();
  std::erase_if(*segments, [&](const Segment& s) { return ChannelOf(s.file.header) != channel; });
  if (segments->empty())
    throw InputError("--channel " + channel + ": no segment of that channel among the files (they hold " + names + ")");
  std::string others;
  for (const auto& c : found)
    if (c != channel) others += (others.empty() ? "" : ", ") + c;
  if (segments->size() < before)
    out->notes.push_back(std::to_string(before - segments->size()) + " segments of " + others +
                         " set aside: --channel " + channel);
  out->channel = channel;
}

// A prologue of another satellite or another image would navigate these
// segments with its orbit and Earth model: refused, naming both.
void CheckPrologueBelongs(const HritHeader& segment, const std::string& prologue_annotation,
                          const SeviriPrologue& prologue) {
  const auto a = NameFields(segment.annotation), b = NameFields(prologue_annotation);
  if (a.size() >= 8 && b.size() >= 8 && a[6] != b[6])
    throw InputError(prologue.source + ": the prologue is of the image of " + b[6] + ", " + segment.source + " of " +
                     a[6] + ": give the prologue of the segments' image");
  if (segment.spacecraft_id != 0 && prologue.satellite_id != 0 && segment.spacecraft_id != prologue.satellite_id)
    throw InputError(prologue.source + ": the prologue is of spacecraft " + std::to_string(prologue.satellite_id) +
                     ", " + segment.source + " of " + std::to_string(segment.spacecraft_id) +
                     " (record 128): give the prologue of the segments' satellite");
}

// The files given, by type: image segments, the SEVIRI prologues (one of
// another mission is set aside with a note) and epilogues with their annotations.
struct HritFileSet {
  std::vector<Segment> segments;
  std::vector<std::pair<SeviriPrologue, std::string>> prologues;
  std::vector<std::pair<std::filesystem::path, std::string>> epilogues;
  std::optional<SeviriPrologue> prologue;
  std::string prologue_annotation;
  std::optional<std::filesystem::path> epilogue_path;
};

HritFileSet SortHritFiles(const std::vector<std::filesystem::path>& paths, ImageInput* out) {
  HritFileSet set;
  std::vector<std::filesystem::path> seen;  // one file named twice is read once: refused before reading it again
  std::uint64_t pixels = 0;
  for (const auto& path : paths) {
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
    for (const auto& other : seen)
      if (!ec && other == canonical)
        throw InputError(path.string() + ": given twice (the same file as an earlier argument)");
    if (!ec) seen.push_back(canonical);
    HritFile f = ReadHritFile(path);
    if (f.header.file_type == 128) {
      // Relayed missions carry prologues of other layouts (GOES, MTSAT,
      // Meteosat first generation, Elektro-L): set aside, not misread.
      const std::string mission = DisseminatingMission(f.header.annotation);
      if (mission.rfind("MSG", 0) != 0) {
        out->notes.push_back(path.string() + ": a prologue of " + (mission.empty() ? "an unnamed mission" : mission) +
                             " (annotation \"" + f.header.annotation +
                             "\"), not a SEVIRI one: set aside, its navigation not read");
        continue;
      }
      set.prologues.emplace_back(ParseSeviriPrologue(f), f.header.annotation);
    } else if (f.header.file_type == 0) {
      CheckSegmentHeaders(f.header);
      pixels += static_cast<std::uint64_t>(f.header.columns) * static_cast<std::uint64_t>(f.header.lines);
      if (pixels > kMaxImagePixels)  // checked as the segments come, before the next is read
        throw InputError(path.string() + ": the segments given so far hold " + std::to_string(pixels) +
                         " pixels, more than limbus reads in an image (" + std::to_string(kMaxImagePixels) + ")");
      set.segments.push_back({std::move(f), 0});
    } else if (f.header.file_type == 129) {
      if (DisseminatingMission(f.header.annotation).rfind("MSG", 0) == 0)
        set.epilogues.emplace_back(path, f.header.annotation);
    } else {
      throw InputError(path.string() + ": HRIT file type " + std::to_string(f.header.file_type) +
                       " is neither an image (0) nor a SEVIRI prologue (128) or epilogue (129)");
    }
  }
  return set;
}

// The prologue and epilogue of the segments' image among those given: a set
// given as dir/* holds other slots' too, set aside with a note. One given
// alone is the one to use (CheckPrologueBelongs names a wrong one); two of
// the segments' own slot are an error.
void ChooseCompanions(const HritHeader& first, HritFileSet* set, ImageInput* out) {
  const auto fields = NameFields(first.annotation);
  const std::string slot = fields.size() >= 8 ? fields[6] : "";
  const auto slot_of = [](const std::string& annotation) {
    const auto f = NameFields(annotation);
    return f.size() >= 8 ? f[6] : std::string();
  };
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < set->prologues.size(); ++i)
    if (set->prologues.size() == 1 || slot_of(set->prologues[i].second) == slot) mine.push_back(i);
  if (mine.size() > 1)
    throw InputError(set->prologues[mine[1]].first.source + ": a second SEVIRI prologue of the segments' image (" +
                     set->prologues[mine[0]].first.source + " was given too): give one");
  if (!mine.empty()) {
    set->prologue = set->prologues[mine[0]].first;
    set->prologue_annotation = set->prologues[mine[0]].second;
  }
  if (set->prologues.size() > mine.size())
    out->notes.push_back(std::to_string(set->prologues.size() - mine.size()) +
                         " SEVIRI prologues of other slots set aside (the segments' slot is " + slot + ")");
  std::size_t other_epilogues = 0;
  for (const auto& [path, annotation] : set->epilogues) {
    if (set->epilogues.size() == 1 || slot_of(annotation) == slot)
      set->epilogue_path = path;
    else
      ++other_epilogues;
  }
  if (other_epilogues > 0)
    out->notes.push_back(std::to_string(other_epilogues) + " SEVIRI epilogues of other slots set aside");
}

}  // namespace

ImageInput ReadHritImage(const std::vector<std::filesystem::path>& paths, const std::string& channel) {
  ImageInput out;
  HritFileSet set = SortHritFiles(paths, &out);
  std::vector<Segment>& segments = set.segments;
  std::optional<SeviriPrologue>& prologue = set.prologue;
  std::string& prologue_annotation = set.prologue_annotation;
  std::optional<std::filesystem::path>& epilogue_path = set.epilogue_path;
  if (segments.empty()) throw InputError(paths.front().string() + ": no image segment among the files given");
  SelectChannel(channel, &segments, &out);
  for (const Segment& s : segments) CheckSameImage(segments.front().file.header, s.file.header);
  const HritHeader& first = segments.front().file.header;
  ChooseCompanions(first, &set, &out);
  if (!prologue && first.agency == HritAgency::kEumetsat) {
    if (const auto path = CompanionPath(first.source, "PRO______")) {
      const HritFile f = ReadHritFile(*path);
      prologue = ParseSeviriPrologue(f);
      prologue_annotation = f.header.annotation;
      out.notes.push_back("SEVIRI prologue found beside the segments: " + path->string());
    }
  }
  if (prologue) CheckPrologueBelongs(first, prologue_annotation, *prologue);
  if (first.agency == HritAgency::kEumetsat && first.channel_id == kHrvChannel) {
    if (!epilogue_path) epilogue_path = CompanionPath(first.source, "EPI______");
    if (!epilogue_path)
      throw InputError(first.source +
                       ": SEVIRI HRV segments need their image's epilogue (EPI file: its "
                       "ActualL15CoverageHRV gives the HRV windows): give it, or put it beside the segments");
    CheckHrvWindows(segments, ParseSeviriHrvCoverage(ReadHritFile(*epilogue_path)), &out);
  }
  OrderSegments(&segments);
  const HritHeader& top = segments.front().file.header;
  out.format = ToString(*top.agency) + " HRIT";
  if (out.channel.empty()) out.channel = ChannelOf(top);  // the segments' names: IR_108, HRV, B11, ...
  out.platform =
      top.agency == HritAgency::kJma
          ? "JMA (Himawari/MTSAT) at " + Fixed(top.projection_lon_deg, 2) + "E"
          : MsgPlatform(top.spacecraft_id != 0 ? top.spacecraft_id : (prologue ? prologue->satellite_id : 0));
  out.instrument = InstrumentOf(top, out.platform, out.channel);
  out.slot_utc = SlotOf(top);
  int height = 0;
  for (const Segment& s : segments) height += s.file.header.lines;
  out.image = cv::Mat(height, top.columns, CV_16UC1);
  int row = 0;
  for (const Segment& s : segments) {
    cv::Mat rows = out.image.rowRange(row, row + s.file.header.lines);
    UnpackHritPixelsInto(s.file, &rows);
    ApplyBrightness(s.file.header, &rows, &out);
    row += s.file.header.lines;
    out.files.push_back(s.file.header.source);
  }
  if (prologue) out.files.push_back(prologue->source);
  AddDataFunctionNote(top, &out);
  if (top.agency == HritAgency::kJma) AddJmaCompensationNotes(segments, &out);
  std::string given;
  for (const Segment& s : segments) given += (given.empty() ? "" : ", ") + std::to_string(s.file.header.segment);
  out.notes.push_back("segments " + given + " of " + std::to_string(top.segment_first) + "-" +
                      std::to_string(top.segment_last) + ", " + std::to_string(top.columns) + " x " +
                      std::to_string(height) + " px, " + std::to_string(top.bits_per_pixel) + " bits");
  out.metadata = BuildMetadata(segments, prologue, height, &out);
  return out;
}

}  // namespace limbus::internal
