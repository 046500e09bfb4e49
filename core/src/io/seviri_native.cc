// MSG SEVIRI Level 1.5 native format (EUMETSAT, "MSG Level 1.5 Native Format
// File Definition", EUM/MSG/SPE/057; the records as satpy's
// seviri_l1b_native reads them):
//   [archive header: 15_MAIN_PRODUCT_HEADER 3674 bytes, 15_SECONDARY_PRODUCT_
//    HEADER 1440 bytes, records of 80 ASCII bytes, name (30) and value (50)]
//   GP_PK_HEADER (22) + GP_PK_SH1 (16), 15_DATA_HEADER (445248 bytes: a
//    version byte, the records of the HRIT prologue, IMPFConfiguration 19786)
//   per image line, south to north: one record per selected VIS/IR channel in
//    channel order (38 packet bytes, 27 line-header bytes, 10-bit counts),
//    then three HRV records when HRV is selected
//   15TRAILER.
// Without the archive header a file holds the full disk and every channel.
// The reader trusts no offset blindly: every line record read must carry the
// channel and the line number the header's layout puts there.
#include "io/seviri_native.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "io/byte_cursor.h"
#include "io/hrit_image.h"
#include "io/number_text.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/io/hrit.h"
#include "limbus/io/limits.h"

namespace limbus::internal {
namespace {

constexpr std::size_t kMainHeaderBytes = 3674, kSecondaryHeaderBytes = 1440, kRecordBytes = 80;
constexpr std::size_t kPacketBytes = 22 + 16, kDataHeaderBytes = 445248, kImpfBytes = 19786;
constexpr std::size_t kLineHeaderBytes = kPacketBytes + 27;
constexpr char kArchiveStart[] = "FormatName                  : NATIVE";
constexpr double kSatelliteHeightKm = 35785.831;  // 42164 km - 6378.169 km: the grid step's reference
// Channel ids 1-12 in the order of SelectedBandIDs and of the line records.
constexpr std::array<const char*, 12> kChannels = {"VIS006", "VIS008", "IR_016", "IR_039", "WV_062", "WV_073",
                                                   "IR_087", "IR_097", "IR_108", "IR_120", "IR_134", "HRV"};

std::string Trim(std::string s) {
  const auto keep = [](char c) { return c != ' ' && c != ':' && c != '\0' && c != '\n' && c != '\r'; };
  while (!s.empty() && !keep(s.back())) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && !keep(s[i])) ++i;
  return s.substr(i);
}

// The secondary product header's records: name -> value.
std::map<std::string, std::string> ProductHeader(const std::vector<unsigned char>& bytes, std::size_t begin,
                                                 std::size_t size) {
  std::map<std::string, std::string> out;
  for (std::size_t at = begin; at + kRecordBytes <= begin + size; at += kRecordBytes) {
    const std::string record(reinterpret_cast<const char*>(bytes.data() + at), kRecordBytes);
    out[Trim(record.substr(0, 30))] = Trim(record.substr(30));
  }
  return out;
}

struct Layout {
  std::size_t header_bytes = 0;
  std::string bands = "XXXXXXXXXXXX";  // SelectedBandIDs
  int south = 1, north = 3712, east = 1, west = 3712;
  int stored_columns = 3712;  // NumberColumnsVISIR: the columns padded to a multiple of 4
  int hrv_columns = 5568;     // per HRV line record
  std::size_t LineBytes(int columns) const { return kLineHeaderBytes + static_cast<std::size_t>(columns) * 10 / 8; }
  int Lines() const { return north - south + 1; }
  int Columns() const { return west - east + 1; }
  std::size_t VisIrCount() const {
    return static_cast<std::size_t>(std::count(bands.begin(), bands.begin() + 11, 'X'));
  }
  bool Hrv() const { return bands.size() >= 12 && bands[11] == 'X'; }
  std::size_t RecordBytes() const {
    return VisIrCount() * LineBytes(stored_columns) + (Hrv() ? 3 * LineBytes(hrv_columns) : 0);
  }
};

int IntField(const std::map<std::string, std::string>& h, const std::string& name, int lo, int hi,
             const std::string& source) {
  const auto it = h.find(name);
  if (it == h.end()) throw InputError(source + ": 15_SECONDARY_PRODUCT_HEADER has no '" + name + "'");
  int v = 0;
  std::istringstream in(it->second);
  // The whole value, spaces either side allowed: "12abc" is not 12.
  const bool whole = static_cast<bool>(in >> v) && (in >> std::ws).eof();
  if (!whole || v < lo || v > hi)
    throw InputError(source + ": 15_SECONDARY_PRODUCT_HEADER " + name + " is \"" + it->second + "\": expected " +
                     std::to_string(lo) + " to " + std::to_string(hi));
  return v;
}

// The header's size: with or without the ASCII archive header.
std::size_t HeaderBytes(bool archive) {
  return (archive ? kMainHeaderBytes + kSecondaryHeaderBytes : 0) + kPacketBytes + kDataHeaderBytes;
}

Layout ReadLayout(const std::vector<unsigned char>& head, bool archive, const std::string& source) {
  Layout l;
  l.header_bytes = HeaderBytes(archive);
  if (!archive) return l;
  const auto h = ProductHeader(head, kMainHeaderBytes, kSecondaryHeaderBytes);
  const auto bands = h.find("SelectedBandIDs");
  if (bands == h.end() || bands->second.size() < 12 ||
      bands->second.substr(0, 12).find_first_not_of("X-") != std::string::npos)
    throw InputError(source + ": 15_SECONDARY_PRODUCT_HEADER SelectedBandIDs must be 12 of 'X' or '-'");
  l.bands = bands->second.substr(0, 12);
  l.south = IntField(h, "SouthLineSelectedRectangle", 1, 3712, source);
  l.north = IntField(h, "NorthLineSelectedRectangle", l.south, 3712, source);
  l.east = IntField(h, "EastColumnSelectedRectangle", 1, 3712, source);
  l.west = IntField(h, "WestColumnSelectedRectangle", l.east, 3712, source);
  l.stored_columns = IntField(h, "NumberColumnsVISIR", 1, 3712, source);
  const int lines = IntField(h, "NumberLinesVISIR", 1, 3712, source);
  const int padded = (l.Columns() + 3) / 4 * 4;
  if (lines != l.Lines() || l.stored_columns != padded)
    throw InputError(source + ": 15_SECONDARY_PRODUCT_HEADER NumberLinesVISIR " + std::to_string(lines) +
                     " and NumberColumnsVISIR " + std::to_string(l.stored_columns) +
                     " do not match the selected "
                     "rectangle (" +
                     std::to_string(l.Lines()) + " lines, " + std::to_string(l.Columns()) + " columns padded to " +
                     std::to_string(padded) + ")");
  if (l.Hrv()) {
    const int hrv = IntField(h, "NumberColumnsHRV", 1, 11136, source);
    l.hrv_columns = l.Columns() < 3712 ? hrv : hrv / 2;  // a full-width HRV line is stored in halves
  }
  return l;
}

// The file's bytes, read where they are needed (a full-disk native file is
// 270 MB; one channel is a tenth of it), or bytes in memory (the fuzz harness).
class NativeBytes {
 public:
  explicit NativeBytes(const std::filesystem::path& path) : source_(path.string()), file_(path, std::ios::binary) {
    if (!file_) throw InputError(source_ + ": cannot open the file");
  }
  NativeBytes(const std::vector<unsigned char>& memory, std::string source)
      : source_(std::move(source)), memory_(&memory) {}
  const std::string& source() const { return source_; }
  std::vector<unsigned char> Read(std::size_t offset, std::size_t n, const std::string& what) {
    std::vector<unsigned char> b(n);
    ReadInto(offset, n, b.data(), what);
    return b;
  }
  // The same into `out` (n bytes).
  void ReadInto(std::size_t offset, std::size_t n, unsigned char* out, const std::string& what) {
    std::size_t got = 0;
    if (memory_) {
      got = offset < memory_->size() ? std::min(n, memory_->size() - offset) : 0;
      std::copy_n(memory_->begin() + static_cast<std::ptrdiff_t>(std::min(offset, memory_->size())), got, out);
    } else {
      file_.clear();
      file_.seekg(static_cast<std::streamoff>(offset));
      file_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
      got = static_cast<std::size_t>(std::max<std::streamsize>(0, file_.gcount()));
    }
    if (got != n)
      throw InputError(source_ + ": truncated: " + what + " needs bytes " + std::to_string(offset) + " to " +
                       std::to_string(offset + n) + " (the file ends before)");
  }

 private:
  std::string source_;
  std::ifstream file_;
  const std::vector<unsigned char>* memory_ = nullptr;
};

int ChannelIndex(const std::string& channel, const Layout& l, const std::string& source) {
  const std::string name = channel.empty() ? "IR_108" : channel;
  const auto it = std::find(kChannels.begin(), kChannels.end(), name);
  if (it == kChannels.end() || name == "HRV")
    throw InputError(source + ": --channel " + name +
                     ": limbus reads the VIS/IR channels VIS006, VIS008, IR_016, IR_039, WV_062, WV_073, IR_087, "
                     "IR_097, IR_108, IR_120, IR_134 (not HRV)");
  const auto index = static_cast<int>(it - kChannels.begin());
  if (l.bands[static_cast<std::size_t>(index)] != 'X')
    throw InputError(source + ": channel " + name + " is not in the file (SelectedBandIDs " + l.bands + ")");
  return index;
}

// One channel's line records, each checked, kept for UnpackChannel (the
// wanted pixels are known only once the header's navigation and the line
// times are).
struct ChannelLines {
  std::size_t line_bytes = 0;          // one record: its header, then the packed counts
  std::vector<unsigned char> records;  // the channel's records, line after line
  std::vector<char> present;           // a blank record: a missing line, its counts 0
  double mid_unix_s = 0.0;             // mid-scan of the line times; 0 with none
  const unsigned char* Counts(int r) const {
    return records.data() + line_bytes * static_cast<std::size_t>(r) + kLineHeaderBytes;
  }
  std::size_t CountBytes() const { return line_bytes - kLineHeaderBytes; }
};

ChannelLines ReadChannelLines(NativeBytes& in, const Layout& l, int index, ReadBuffers* buffers) {
  const std::string& source = in.source();
  std::size_t slot = 0;  // the channel's record among the selected VIS/IR ones
  for (int k = 0; k < index; ++k) slot += l.bands[static_cast<std::size_t>(k)] == 'X' ? 1 : 0;
  ChannelLines out;
  out.line_bytes = l.LineBytes(l.stored_columns);
  const auto lines = static_cast<std::size_t>(l.Lines());
  auto at = [&](int r) {
    return l.header_bytes + static_cast<std::size_t>(r) * l.RecordBytes() + slot * out.line_bytes;
  };
  if (buffers) out.records = buffers->TakeBytes();
  out.records.resize(out.line_bytes * lines);  // of a reused buffer, the bytes are not zeroed again
  if (l.RecordBytes() == out.line_bytes) {     // this channel alone: its records follow each other, one read
    in.ReadInto(at(0), out.records.size(), out.records.data(),
                "lines " + std::to_string(l.south) + "-" + std::to_string(l.north));
  } else {
    for (int r = 0; r < l.Lines(); ++r)
      in.ReadInto(at(r), out.line_bytes, out.records.data() + out.line_bytes * static_cast<std::size_t>(r),
                  "line " + std::to_string(l.south + r));
  }
  out.present.assign(lines, 0);
  // As the HRIT reader: a time before 1977 (the first geostationary imager) is
  // unset; one after 2100 is no time of this image.
  constexpr double kEarliestUnixS = 220924800.0, kLatestUnixS = 4102444800.0;
  double first = 0.0, last = 0.0;
  for (int r = 0; r < l.Lines(); ++r) {
    const std::size_t begin = out.line_bytes * static_cast<std::size_t>(r);
    ByteCursor c(out.records, begin + kPacketBytes, begin + out.line_bytes, source, "line record");
    c.Skip(1 + 2 + 10);
    const auto line = static_cast<long long>(c.Unsigned(4));
    const auto channel = static_cast<int>(c.Unsigned(1));
    const double acquired = CdsUnixSeconds(c);
    const auto header = out.records.begin() + static_cast<std::ptrdiff_t>(begin);
    if (std::all_of(header + kPacketBytes, header + kLineHeaderBytes, [](auto v) { return v == 0; })) continue;
    if (channel != index + 1 || line != l.south + r)
      throw InputError(source + ": the record at byte " + std::to_string(at(r)) + " holds channel " +
                       std::to_string(channel) + ", line " + std::to_string(line) + " where the header's layout puts " +
                       kChannels[static_cast<std::size_t>(index)] + " (" + std::to_string(index + 1) + "), line " +
                       std::to_string(l.south + r) + ": not the native format limbus reads, or a damaged file");
    if (acquired > kLatestUnixS)
      throw InputError(source + ": line " + std::to_string(line) + "'s acquisition time " +
                       UtcTime::FromUnixSeconds(acquired).ToIso8601() +
                       " is after 2100-01-01: not a time of this image");
    if (acquired >= kEarliestUnixS) {
      first = first == 0.0 ? acquired : std::min(first, acquired);
      last = std::max(last, acquired);
    }
    out.present[static_cast<std::size_t>(r)] = 1;
  }
  if (last - first > 3600.0)
    throw InputError(source + ": the line times span " +
                     std::to_string(static_cast<long long>((last - first) / 3600.0)) + " h, from " +
                     UtcTime::FromUnixSeconds(first).ToIso8601() + " to " + UtcTime::FromUnixSeconds(last).ToIso8601() +
                     ": a SEVIRI scan takes 12 min; a damaged file?");
  out.mid_unix_s = 0.5 * (first + last);
  return out;
}

// Blank line records are missing lines: their pixels stay 0 (a fill value,
// never an edge point), and a note says so; all blank is an InputError.
void NoteBlankLines(const ChannelLines& lines, int index, const std::string& source, ImageInput* out) {
  const auto blank = std::count(lines.present.begin(), lines.present.end(), 0);
  if (blank == static_cast<std::ptrdiff_t>(lines.present.size()))
    throw InputError(source + ": every one of the " + std::to_string(blank) + " line records of " +
                     kChannels[static_cast<std::size_t>(index)] + " is blank: no line of the image is in the file");
  if (blank > 0)
    out->notes.push_back(std::to_string(blank) + " of " + std::to_string(lines.present.size()) + " lines of " +
                         kChannels[static_cast<std::size_t>(index)] +
                         " are blank records (missing lines): their pixels are 0, a fill value");
}

// The counts, every pixel or only the wanted spans of each line (the rest 0):
// four 10-bit pixels in each five bytes, so a span is unpacked from the group
// of four its first pixel is in (and only its own pixels kept). On a full
// disk the limb band's spans are about a tenth of the pixels.
cv::Mat UnpackChannel(const ChannelLines& lines, const Layout& l, const std::vector<LineSpans>* wanted,
                      ReadBuffers* buffers) {
  cv::Mat counts =
      buffers ? buffers->ZeroImage16(l.Lines(), l.Columns()) : cv::Mat(l.Lines(), l.Columns(), CV_16UC1, cv::Scalar(0));
  std::vector<std::uint16_t> scratch;
  for (int r = 0; r < l.Lines(); ++r) {
    if (!lines.present[static_cast<std::size_t>(r)]) continue;
    const unsigned char* data = lines.Counts(r);
    auto* row = counts.ptr<std::uint16_t>(r);
    auto unpack = [&](int begin, int end) {  // columns [begin, end), clipped to the image
      begin = std::clamp(begin, 0, l.Columns());
      end = std::clamp(end, begin, l.Columns());
      const int group = begin / 4 * 4;  // the first pixel of begin's five bytes
      if (end <= begin) return;
      if (group == begin) {
        UnpackBits(data + group / 4 * 5, lines.CountBytes() - group / 4 * 5, 10, row + begin,
                   static_cast<std::size_t>(end - begin));
        return;
      }
      // Into scratch from the group's start; only [begin, end) to the image.
      scratch.resize(static_cast<std::size_t>(end - group));
      UnpackBits(data + group / 4 * 5, lines.CountBytes() - group / 4 * 5, 10, scratch.data(), scratch.size());
      std::copy(scratch.begin() + (begin - group), scratch.end(), row + begin);
    };
    if (!wanted) {
      unpack(0, l.Columns());
      continue;
    }
    const LineSpans& line = (*wanted)[static_cast<std::size_t>(r)];
    for (int s = 0; s < std::min(line.count, 2); ++s) {  // a LineSpans holds two at most
      const auto& [begin, end] = line.spans[static_cast<std::size_t>(s)];
      unpack(begin, end);
    }
  }
  if (buffers && wanted) buffers->MarkWritten(*wanted);
  return counts;
}

// The image from the line records: every pixel, or with options.wanted only
// the wanted ones (noted in `out`).
cv::Mat UnpackImage(const ChannelLines& lines, const Layout& l, const ReadOptions& options, const ImageMetadata& m,
                    ImageInput* out) {
  std::optional<std::vector<LineSpans>> wanted;
  if (options.wanted) wanted = options.wanted(m);
  if (!wanted || wanted->size() != static_cast<std::size_t>(l.Lines()))
    return UnpackChannel(lines, l, nullptr, options.buffers);
  long long pixels = 0;
  for (const LineSpans& line : *wanted)
    for (int s = 0; s < std::min(line.count, 2); ++s) {  // a LineSpans holds two at most
      const auto& [begin, end] = line.spans[static_cast<std::size_t>(s)];
      pixels += std::max(0, end - begin);
    }
  out->wanted_only = true;
  out->notes.push_back("unpacked only the wanted pixels: " + std::to_string(pixels) + " of " +
                       std::to_string(static_cast<long long>(l.Lines()) * l.Columns()) + ", every other one 0");
  return UnpackChannel(lines, l, &*wanted, options.buffers);
}

}  // namespace

bool LooksLikeSeviriNative(const unsigned char* head, std::size_t n) {
  return n >= sizeof kArchiveStart - 1 && std::memcmp(head, kArchiveStart, sizeof kArchiveStart - 1) == 0;
}

namespace {

ImageInput Read(NativeBytes& in, const ReadOptions& options) {
  const std::string& channel = options.channel;
  const std::string source = in.source();
  const auto first = in.Read(0, sizeof kArchiveStart - 1, "the first bytes");
  const bool archive = LooksLikeSeviriNative(first.data(), first.size());
  const std::size_t header_bytes = HeaderBytes(archive);
  const auto head = in.Read(0, header_bytes, "the header");
  const Layout l = ReadLayout(head, archive, source);
  const std::size_t data_header = header_bytes - kDataHeaderBytes;
  const SeviriPrologue p = ParseSeviriLevel15Header(head, data_header + 1, header_bytes - kImpfBytes, source);
  if (p.grid_origin != 2 || p.grid_lines != 3712 || p.grid_columns != 3712 ||
      !(p.grid_column_step_km > 2.9 && p.grid_column_step_km < 3.1 && p.grid_line_step_km > 2.9 &&
        p.grid_line_step_km < 3.1))
    throw InputError(source +
                     ": 15_DATA_HEADER ImageDescription.ReferenceGridVIS_IR: " + std::to_string(p.grid_columns) +
                     " x " + std::to_string(p.grid_lines) + ", steps " + Fixed(p.grid_column_step_km, 6) + " / " +
                     Fixed(p.grid_line_step_km, 6) + " km, origin " + std::to_string(p.grid_origin) +
                     "; limbus reads the 3712 x 3712 grid of about 3 km from the "
                     "south-east corner (origin 2)");
  const int index = ChannelIndex(channel, l, source);
  ImageInput out;
  out.format = "SEVIRI native";
  out.platform = MsgPlatform(p.satellite_id);
  out.instrument = "SEVIRI";
  // The slot: the repeat cycle's true start (seconds after the nominal one) to the minute.
  out.slot_utc = UtcTime::FromUnixSeconds(std::floor(p.repeat_cycle_start.UnixSeconds() / 60.0) * 60.0);
  out.files = {source};
  out.channel = kChannels[static_cast<std::size_t>(index)];
  ChannelLines lines = ReadChannelLines(in, l, index, options.buffers);
  const double mid_unix_s = lines.mid_unix_s;
  NoteBlankLines(lines, index, source, &out);
  ImageMetadata m;
  m.source = source;
  m.width_px = l.Columns();
  m.height_px = l.Lines();
  m.band = index <= 2 ? Band::kVisible : Band::kInfrared;
  out.navigation.push_back({"image.band", ToString(m.band),
                            std::string("channel ") + kChannels[static_cast<std::size_t>(index)] +
                                (channel.empty() ? " (the default; --channel chooses)" : "") +
                                " (VIS006, VIS008, IR_016: reflected sunlight)"});
  if (mid_unix_s > 0.0) {
    m.utc = UtcTime::FromUnixSeconds(mid_unix_s);
    out.navigation.push_back({"image.utc", m.utc.ToIso8601(), "mid-scan of the line records' acquisition times"});
  } else {
    m.utc = p.repeat_cycle_start;
    out.navigation.push_back(
        {"image.utc", m.utc.ToIso8601(), "PlannedAcquisitionTime.TrueRepeatCycleStart (no line times)"});
  }
  // The grid step at the sub-satellite point as CGMS factors; line 1 is the
  // south and column 1 the east (origin 2), so both are negative, as in HRIT.
  CgmsParameters g;
  constexpr double k = 65536.0 * kPi / 180.0;
  g.cfac = -k / (p.grid_column_step_km / kSatelliteHeightKm);
  g.lfac = -k / (p.grid_line_step_km / kSatelliteHeightKm);
  g.coff = p.grid_columns / 2 - l.east;  // 0-based: full-disk COFF 1856 (1-based) at image column 1856 - east
  g.loff = p.grid_lines / 2 - l.south;
  g.sweep = Sweep::kY;
  const std::string offset_from = ApplyHalfPixelOffset(p, false, &g, &out);
  m.sensor = std::make_shared<CgmsGeosSensor>(g);
  out.navigation.push_back({"sensor",
                            "cfac " + Fixed(g.cfac, 1) + ", lfac " + Fixed(g.lfac, 1) + ", coff " + Fixed(g.coff, 1) +
                                ", loff " + Fixed(g.loff, 1) + " (0-based)",
                            "ReferenceGridVIS_IR steps over " + Fixed(kSatelliteHeightKm, 3) +
                                " km; the selected rectangle's south line and east column" + offset_from +
                                "; sweep y"});
  out.notes.push_back("lines " + std::to_string(l.south) + "-" + std::to_string(l.north) + ", columns " +
                      std::to_string(l.east) + "-" + std::to_string(l.west) + " of the 3712 x 3712 grid; channel " +
                      kChannels[static_cast<std::size_t>(index)] + " of " + l.bands);
  ApplySeviriLevel15Header(p, &m, &out);
  out.metadata = m;
  out.image = UnpackImage(lines, l, options, m, &out);
  if (options.buffers) options.buffers->GiveBackBytes(std::move(lines.records));
  return out;
}

}  // namespace

ImageInput ReadSeviriNative(const std::filesystem::path& path, const ReadOptions& options) {
  NativeBytes in(path);
  return Read(in, options);
}

ImageInput ReadSeviriNativeMemory(const std::vector<unsigned char>& bytes, const std::string& source,
                                  const std::string& channel) {
  NativeBytes in(bytes, source);
  ReadOptions options;
  options.channel = channel;
  return Read(in, options);
}

}  // namespace limbus::internal
