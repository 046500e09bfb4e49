// GOES-R ABI netCDF (GOES-R Product User Guide, vol. 3 (L1b) and 5 (L2+),
// section 5.1.2 "ABI Fixed Grid"): the fixed grid's scan angles x (east-west)
// and y (north-south, positive north) in radians are x = x_offset + x_scale *
// column and y = y_offset + y_scale * row; the projection variable
// goes_imager_projection gives the perspective point height, the ellipsoid and
// the sweep axis. Mapped onto limbus's CGMS model (sweep x, y positive south):
// CFAC = 2^16 pi / (180 x_scale), COFF = -x_offset / x_scale, LFAC = -2^16 pi /
// (180 y_scale), LOFF = -y_offset / y_scale.
#include "io/goes_netcdf.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include <netcdf.h>
#include <netcdf_mem.h>

#include "io/netcdf_thread.h"
#include "io/number_text.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/io/limits.h"

namespace limbus::internal {
namespace {

// Lines [n0, n1) and columns [c0, c1) of the image.
struct Rect {
  int n0 = 0, n1 = 0, c0 = 0, c1 = 0;
};

class NetcdfFile {
 public:
  explicit NetcdfFile(const std::filesystem::path& path) : source_(path.string()) {
    Check(nc_open(source_.c_str(), NC_NOWRITE, &id_), "cannot open as netCDF");
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
    if (!ec) CheckClassicSize(bytes);
  }
  // libnetcdf reads `bytes` in place; they must outlive the file.
  NetcdfFile(std::vector<unsigned char>& bytes, std::string source) : source_(std::move(source)) {
    Check(nc_open_mem(source_.c_str(), NC_NOWRITE, bytes.size(), bytes.data(), &id_), "cannot open as netCDF");
    CheckClassicSize(bytes.size());
  }
  ~NetcdfFile() { nc_close(id_); }
  NetcdfFile(const NetcdfFile&) = delete;
  NetcdfFile& operator=(const NetcdfFile&) = delete;

  const std::string& source() const { return source_; }
  std::optional<int> FindVariable(const char* name) const {
    int var = 0;
    return nc_inq_varid(id_, name, &var) == NC_NOERR ? std::optional(var) : std::nullopt;
  }
  int Variable(const char* name, const std::string& why) const {
    const auto var = FindVariable(name);
    if (!var) throw InputError(source_ + ": no variable '" + name + "' (" + why + ")");
    return *var;
  }
  std::optional<double> NumberAttribute(int var, const char* name) const {
    double v = 0.0;
    if (nc_get_att_double(id_, var, name, &v) != NC_NOERR || !std::isfinite(v)) return std::nullopt;
    return v;
  }
  double RequiredNumber(int var, const char* var_name, const char* name) const {
    const auto v = NumberAttribute(var, name);
    if (!v) throw InputError(source_ + ": variable '" + var_name + "': no finite numeric attribute '" + name + "'");
    return *v;
  }
  // A variable's first value as stored, NaN included; nullopt when there is no such variable or value.
  std::optional<double> FirstValue(const char* name) const {
    const auto var = FindVariable(name);
    if (!var || Count(*var) < 1) return std::nullopt;
    const std::vector<std::size_t> start(Shape(*var).size(), 0);
    double v = 0.0;
    if (nc_get_var1_double(id_, *var, start.data(), &v) != NC_NOERR) return std::nullopt;
    return v;
  }
  // A variable's first value (a scalar such as band_wavelength or t).
  std::optional<double> ScalarNumber(const char* name) const {
    const auto var = FindVariable(name);
    if (!var) return std::nullopt;
    const auto count = Count(*var);
    if (count < 1 || count > 64) return std::nullopt;
    std::vector<double> v(count);
    if (nc_get_var_double(id_, *var, v.data()) != NC_NOERR || !std::isfinite(v[0])) return std::nullopt;
    return v[0];
  }
  std::string TextAttribute(int var, const char* name) const {
    std::size_t length = 0;
    nc_type type = NC_NAT;
    if (nc_inq_att(id_, var, name, &type, &length) != NC_NOERR || type != NC_CHAR || length > 4096) return "";
    std::string s(length, '\0');
    if (nc_get_att_text(id_, var, name, s.data()) != NC_NOERR) return "";
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  std::vector<std::size_t> Shape(int var) const {
    int ndims = 0;
    Check(nc_inq_varndims(id_, var, &ndims), "cannot read a variable's dimensions");
    if (ndims < 0 || ndims > 8) throw InputError(source_ + ": a variable has " + std::to_string(ndims) + " dimensions");
    std::vector<int> dims(static_cast<std::size_t>(ndims));
    Check(nc_inq_vardimid(id_, var, dims.data()), "cannot read a variable's dimensions");
    std::vector<std::size_t> shape;
    for (int d : dims) {
      std::size_t n = 0;
      Check(nc_inq_dimlen(id_, d, &n), "cannot read a dimension's length");
      shape.push_back(n);
    }
    return shape;
  }
  // The number of values in a variable, saturating at SIZE_MAX.
  std::size_t Count(int var) const {
    std::size_t count = 1;
    for (std::size_t n : Shape(var)) count = n != 0 && count > SIZE_MAX / n ? SIZE_MAX : count * n;
    return count;
  }
  nc_type Type(int var) const {
    nc_type type = NC_NAT;
    Check(nc_inq_vartype(id_, var, &type), "cannot read a variable's type");
    return type;
  }
  // Stored as 16-bit unsigned values: NC_USHORT, or NC_SHORT with _Unsigned "true".
  bool Is16Bit(int var, bool as_unsigned) const {
    const nc_type type = Type(var);
    return type == NC_USHORT || (type == NC_SHORT && as_unsigned);
  }
  // A whole 16-bit variable straight into `out` without libnetcdf's per-value
  // conversion (a third of the read's time on a 5424^2 image): NC_USHORT as
  // is, NC_SHORT with _Unsigned "true" as its bits (the same as the unsigned
  // values). False for any other type: then RawInts.
  bool Raw16(int var, std::size_t count, bool as_unsigned, std::uint16_t* out) const {
    if (Count(var) != count) throw InputError(source_ + ": a variable does not hold the values its shape says");
    if (!Is16Bit(var, as_unsigned)) return false;
    if (Type(var) == NC_USHORT)
      Check(nc_get_var_ushort(id_, var, out), "cannot read the data");
    else  // short and unsigned short may alias each other (the same type but for the sign)
      Check(nc_get_var_short(id_, var, reinterpret_cast<short*>(out)), "cannot read the data");
    return true;
  }
  // A rectangle of a 16-bit variable (Is16Bit) into the same place of `image` (CV_16UC1).
  void Read16(int var, const Rect& r, cv::Mat* image) const {
    const std::size_t start[2] = {static_cast<std::size_t>(r.n0), static_cast<std::size_t>(r.c0)};
    const std::size_t count[2] = {static_cast<std::size_t>(r.n1 - r.n0), static_cast<std::size_t>(r.c1 - r.c0)};
    std::vector<std::uint16_t> block(count[0] * count[1]);
    if (Type(var) == NC_USHORT)
      Check(nc_get_vara_ushort(id_, var, start, count, block.data()), "cannot read the data");
    else  // short's bits, as in Raw16
      Check(nc_get_vara_short(id_, var, start, count, reinterpret_cast<short*>(block.data())), "cannot read the data");
    for (std::size_t k = 0; k < count[0]; ++k)
      std::copy_n(block.data() + k * count[1], count[1], image->ptr<std::uint16_t>(r.n0 + static_cast<int>(k)) + r.c0);
  }
  // The variable's chunk lines and columns; {0, 0} when it is stored contiguously.
  std::pair<int, int> ChunkShape(int var) const {
    int storage = NC_CONTIGUOUS;
    std::size_t chunks[2] = {0, 0};
    if (Shape(var).size() != 2 || nc_inq_var_chunking(id_, var, &storage, chunks) != NC_NOERR || storage != NC_CHUNKED)
      return {0, 0};
    return {static_cast<int>(std::min<std::size_t>(chunks[0], 1 << 20)),
            static_cast<int>(std::min<std::size_t>(chunks[1], 1 << 20))};
  }
  // A whole NC_BYTE variable (such as DQF) as it is stored; nullopt for other types.
  std::optional<std::vector<signed char>> RawBytes(int var, std::size_t count) const {
    if (Count(var) != count) throw InputError(source_ + ": a variable does not hold the values its shape says");
    if (Type(var) != NC_BYTE) return std::nullopt;
    std::vector<signed char> out(count);
    Check(nc_get_var_schar(id_, var, out.data()), "cannot read the data");
    return out;
  }
  // Raw (unscaled) values of a whole variable, as int (shorts read as unsigned where _Unsigned says so).
  std::vector<int> RawInts(int var, std::size_t count, bool as_unsigned) const {
    if (Count(var) != count) throw InputError(source_ + ": a variable does not hold the values its shape says");
    std::vector<int> out(count);
    if (as_unsigned) {
      std::vector<unsigned short> raw(count);
      Check(nc_get_var_ushort(id_, var, raw.data()), "cannot read the data");
      std::copy(raw.begin(), raw.end(), out.begin());
    } else {
      Check(nc_get_var_int(id_, var, out.data()), "cannot read the data");
    }
    return out;
  }

 private:
  void Check(int status, const std::string& what) const {
    if (status != NC_NOERR) throw InputError(source_ + ": " + what + " (" + nc_strerror(status) + ")");
  }
  // A classic, 64-bit-offset or CDF-5 file holds every variable's values
  // after its header: shorter, it was cut (libnetcdf reads zeros past the
  // end, so the image would lose its lower part without a word). netCDF-4
  // (HDF5) checks itself.
  void CheckClassicSize(std::uintmax_t file_bytes) const {
    int format = 0, vars = 0;
    if (nc_inq_format(id_, &format) != NC_NOERR || format == NC_FORMAT_NETCDF4 || format == NC_FORMAT_NETCDF4_CLASSIC ||
        nc_inq_nvars(id_, &vars) != NC_NOERR)
      return;
    long double needed = 0.0L;
    for (int var = 0; var < vars; ++var) {
      std::size_t size = 0;
      if (nc_inq_type(id_, Type(var), nullptr, &size) != NC_NOERR) continue;
      needed += static_cast<long double>(Count(var)) * static_cast<long double>(size);
    }
    if (needed > static_cast<long double>(file_bytes))
      throw InputError(source_ + ": the file is " + std::to_string(file_bytes) + " bytes, its variables' values " +
                       std::to_string(static_cast<unsigned long long>(needed)) +
                       " bytes: it was cut short (an incomplete download or copy?)");
  }
  std::string source_;
  int id_ = -1;
};

struct Axis {
  double scale = 0.0, offset = 0.0;
  std::size_t size = 0;
};

Axis ReadAxis(const NetcdfFile& f, const char* name) {
  const int var = f.Variable(name, "the ABI fixed grid scan angle, radians");
  Axis a;
  a.scale = f.RequiredNumber(var, name, "scale_factor");
  a.offset = f.RequiredNumber(var, name, "add_offset");
  const auto shape = f.Shape(var);
  if (shape.size() != 1 || a.scale == 0.0)
    throw InputError(f.source() + ": variable '" + name + "': expected one dimension and a non-zero scale_factor");
  a.size = shape[0];
  // The fixed grid spans the Earth's +-0.151872 rad (PUG 5.1.2.8); an axis
  // beyond +-0.5 rad or with a step outside 1e-7..1e-2 rad is not a grid.
  const double last = a.offset + a.scale * static_cast<double>(a.size == 0 ? 0 : a.size - 1);
  const double step = std::fabs(a.scale);
  if (!(step >= 1e-7 && step <= 1e-2 && std::fabs(a.offset) <= 0.5 && std::fabs(last) <= 0.5))
    throw InputError(f.source() + ": variable '" + name + "': scale_factor " + Significant(a.scale, 8) +
                     " and add_offset " + Significant(a.offset, 8) + " rad give scan angles to " +
                     Significant(last, 8) + " rad (expected a step of 1e-7 to 1e-2 rad within +-0.5 rad)");
  return a;
}

void ReadProjection(const NetcdfFile& f, const Axis& x, const Axis& y, ImageMetadata* m, ImageInput* out) {
  const char* name = "goes_imager_projection";
  const int var = f.Variable(name, "the ABI fixed grid projection");
  const double h = f.RequiredNumber(var, name, "perspective_point_height");
  const double a = f.RequiredNumber(var, name, "semi_major_axis");
  const double b = f.RequiredNumber(var, name, "semi_minor_axis");
  const double lon = f.RequiredNumber(var, name, "longitude_of_projection_origin");
  const std::string sweep = f.TextAttribute(var, "sweep_angle_axis");
  if (!(a > 6.0e6 && a < 7.0e6 && b > 6.0e6 && b <= a && h > 1.0e7 && h < 1.0e8 && std::fabs(lon) <= 360.0))
    throw InputError(f.source() + ": variable '" + name + "': semi axes " + Significant(a, 10) + ", " +
                     Significant(b, 10) + " m, height " + Significant(h, 10) + " m or longitude " +
                     Significant(lon, 8) +
                     " deg out of range (expected an Earth ellipsoid and a geostationary height)");
  if (sweep != "x" && sweep != "y")
    throw InputError(f.source() + ": variable '" + name +
                     "': attribute 'sweep_angle_axis' must be \"x\" or \"y\", got \"" + sweep + "\"");
  m->body = BodyEllipsoid(a, b, "GOES-R fixed grid ellipsoid");
  m->satellite = SatelliteState::FromSubsatellitePoint(RadFromDeg(lon), a + h);
  CgmsParameters p;
  constexpr double k = 65536.0 * kPi / 180.0;
  p.cfac = k / x.scale;
  p.coff = -x.offset / x.scale;
  p.lfac = -k / y.scale;
  p.loff = -y.offset / y.scale;
  p.sweep = sweep == "x" ? Sweep::kX : Sweep::kY;
  m->sensor = std::make_shared<CgmsGeosSensor>(p);
  const std::string from = std::string(name) + " attributes";
  out->navigation.push_back(
      {"satellite.subsatellite_lon_deg", Significant(lon, 8), from + " longitude_of_projection_origin"});
  out->navigation.push_back(
      {"satellite.distance_m", Significant(a + h, 10), from + " semi_major_axis + perspective_point_height"});
  out->navigation.push_back(
      {"body", Significant(a, 10) + " / " + Significant(b, 12) + " m", from + " semi_major_axis, semi_minor_axis"});
  out->navigation.push_back({"sensor",
                             "cfac " + Significant(p.cfac, 10) + ", lfac " + Significant(p.lfac, 10) + ", coff " +
                                 Significant(p.coff, 10) + ", loff " + Significant(p.loff, 10) + ", sweep " + sweep,
                             "x and y scale_factor and add_offset (PUG fixed grid), sweep_angle_axis"});
}

void ReadBandAndTime(const NetcdfFile& f, ImageMetadata* m, ImageInput* out) {
  if (const auto id = f.ScalarNumber("band_id"); id && *id >= 1 && *id <= 16) {
    char name[8];
    std::snprintf(name, sizeof name, "C%02d", static_cast<int>(std::lround(*id)));
    out->channel = name;  // ABI's channel names, C01 .. C16
  }
  if (const auto w = f.ScalarNumber("band_wavelength")) {
    m->band = *w < 3.0 ? Band::kVisible : Band::kInfrared;
    out->navigation.push_back({"image.band", ToString(m->band),
                               "band_wavelength " + Significant(*w, 4) + " um (below 3 um: reflected sunlight)"});
  } else if (const auto id = f.ScalarNumber("band_id")) {
    m->band = *id <= 6 ? Band::kVisible : Band::kInfrared;
    out->navigation.push_back(
        {"image.band", ToString(m->band), "band_id " + Significant(*id, 3) + " (1-6 reflective)"});
  } else {
    throw InputError(f.source() +
                     ": neither 'band_wavelength' nor 'band_id': cannot tell a visible from an infrared "
                     "band; give --meta");
  }
  if (const auto t = f.ScalarNumber("t")) {  // seconds since 2000-01-01T12:00:00Z, mid-scan (PUG)
    constexpr double kJ2000Unix = 946728000.0;
    if (!(*t >= 0.0 && *t <= 3.16e9))
      throw InputError(f.source() + ": variable 't' is " + Significant(*t, 6) +
                       ": expected seconds since 2000-01-01T12:00:00Z, 0 to 3.16e9 (this century)");
    const double unix_s = kJ2000Unix + *t;
    m->utc = UtcTime::FromUnixSeconds(unix_s);
    out->navigation.push_back({"image.utc", m->utc.ToIso8601(), "variable t (mid-scan, seconds since J2000)"});
    return;
  }
  // A variable t that is there but no number (NaN, or not one value) is its own error, not "no variable t".
  if (const auto t = f.FirstValue("t"))
    throw InputError(f.source() + ": variable 't' is " + Significant(*t, 6) +
                     ": expected seconds since 2000-01-01T12:00:00Z, 0 to 3.16e9 (this century)");
  const std::string start = f.TextAttribute(NC_GLOBAL, "time_coverage_start");
  try {
    m->utc = UtcTime::Parse(start);
  } catch (const std::invalid_argument& e) {
    throw InputError(f.source() + ": no variable 't' and global attribute 'time_coverage_start' \"" + start +
                     "\" is not a time: " + e.what());
  }
  out->navigation.push_back({"image.utc", m->utc.ToIso8601(), "global attribute time_coverage_start"});
}

// The rectangles of whole storage chunks (blocks of `block_rows` lines when
// the variable is stored contiguously) that hold every wanted pixel: per block
// of lines, the wanted spans widened to whole chunk columns, overlapping ones
// merged. Reading these costs about what the wanted pixels do, plus a chunk's
// width each side, and nothing of a chunk that holds none.
std::vector<Rect> WantedRectangles(const std::vector<LineSpans>& wanted, int rows, int cols, int block_rows,
                                   int block_cols) {
  std::vector<Rect> out;
  for (int n0 = 0; n0 < rows; n0 += block_rows) {
    const int n1 = std::min(rows, n0 + block_rows);
    std::vector<std::pair<int, int>> spans;
    for (int n = n0; n < n1; ++n) {
      const LineSpans& line = wanted[static_cast<std::size_t>(n)];
      for (int k = 0; k < std::clamp(line.count, 0, 2); ++k) {
        const int b = std::clamp(line.spans[static_cast<std::size_t>(k)].first, 0, cols),
                  e = std::clamp(line.spans[static_cast<std::size_t>(k)].second, 0, cols);
        if (e > b)
          spans.emplace_back(b / block_cols * block_cols,
                             std::min(cols, (e + block_cols - 1) / block_cols * block_cols));
      }
    }
    std::sort(spans.begin(), spans.end());
    for (const auto& [b, e] : spans) {
      if (!out.empty() && out.back().n0 == n0 && b <= out.back().c1)
        out.back().c1 = std::max(out.back().c1, e);
      else
        out.push_back({n0, n1, b, e});
    }
  }
  return out;
}

// The stored values as a 16-bit image, fill values 0; DQF counted into a note.
// With `wanted`, and a 16-bit variable, only the rectangles of whole chunks
// that hold the wanted pixels are read (every other pixel is 0) and DQF is not
// counted; a variable of another type is read whole.
cv::Mat ReadPixels(const NetcdfFile& f, int var, const char* name, int rows, int cols,
                   const std::vector<LineSpans>* wanted, ImageInput* out) {
  const bool as_unsigned = f.TextAttribute(var, "_Unsigned") == "true";
  const auto fill = f.NumberAttribute(var, "_FillValue");
  const double scale = f.NumberAttribute(var, "scale_factor").value_or(1.0);
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  std::vector<Rect> rects = {{0, rows, 0, cols}};
  cv::Mat image;
  std::vector<int> raw;  // a variable of another type than 16 bits, as ints
  if (wanted && wanted->size() == static_cast<std::size_t>(rows) && f.Is16Bit(var, as_unsigned)) {
    const auto [chunk_rows, chunk_cols] = f.ChunkShape(var);
    rects = WantedRectangles(*wanted, rows, cols, chunk_rows > 0 ? chunk_rows : 64, chunk_cols > 0 ? chunk_cols : 1);
    image = cv::Mat::zeros(rows, cols, CV_16UC1);
    for (const Rect& r : rects) f.Read16(var, r, &image);
    out->wanted_only = true;
  } else {
    image.create(rows, cols, CV_16UC1);
    // 16-bit data land in the image itself; other types go through ints.
    if (!f.Raw16(var, n, as_unsigned, image.ptr<std::uint16_t>())) raw = f.RawInts(var, n, as_unsigned);
  }
  auto* o = image.ptr<std::uint16_t>();
  const auto value = [&raw, o](std::size_t i) { return raw.empty() ? static_cast<int>(o[i]) : raw[i]; };
  const auto for_each_read = [&rects, cols](auto&& visit) {
    for (const Rect& r : rects)
      for (int row = r.n0; row < r.n1; ++row)
        for (int c = r.c0; c < r.c1; ++c) visit(static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + c);
  };
  int lo = 65535, hi = 0;
  // Compared as doubles: an int is exact in a double, and a fill value out of int range matches nothing.
  const auto is_fill = [&fill](int v) { return fill && static_cast<double>(v) == *fill; };
  for_each_read([&](std::size_t i) {
    if (const int v = value(i); !is_fill(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  });
  // Only fill values where the band was read: an image of 0 (the pipeline then finds no limb there, and the caller
  // reads the file whole); for the whole file, an error.
  if (hi < lo && out->wanted_only) lo = hi = 0;
  if (hi < lo) throw InputError(f.source() + ": variable '" + name + "' holds only fill values");
  if (lo < 0 || hi > 65535)
    throw InputError(f.source() + ": variable '" + name + "' holds values " + std::to_string(lo) + " to " +
                     std::to_string(hi) + "; limbus reads 0 to 65535 (unsigned 16-bit)");
  long long filled = 0, read_pixels = 0;
  for_each_read([&](std::size_t i) {
    const int raw_value = value(i);
    const bool fill_value = is_fill(raw_value);
    filled += fill_value ? 1 : 0;
    ++read_pixels;
    o[i] = static_cast<std::uint16_t>(fill_value ? 0 : scale < 0 ? hi - raw_value : raw_value);
  });
  out->notes.push_back(std::string("pixels: ") + name + " as stored (" + (as_unsigned ? "unsigned" : "signed") + "), " +
                       std::to_string(filled) + " fill values set to 0" +
                       (scale < 0 ? "; negative scale_factor: turned round so the disk is bright" : ""));
  if (out->wanted_only) {
    out->notes.push_back("read only the wanted pixels' chunks: " + std::to_string(read_pixels) + " of " +
                         std::to_string(n) + " pixels in " + std::to_string(rects.size()) +
                         " rectangles, the others 0; DQF not counted");
    return image;
  }
  if (const auto dqf = f.FindVariable("DQF"); dqf && f.Count(*dqf) != n) {
    out->notes.push_back("DQF: not counted, its shape differs from " + std::string(name) + "'s");
  } else if (dqf) {
    long long counts[5] = {};
    if (const auto bytes = f.RawBytes(*dqf, n)) {
      for (const signed char v : *bytes)
        if (v >= 0 && v <= 4) ++counts[static_cast<int>(v)];
    } else {
      for (const int v : f.RawInts(*dqf, n, false))
        if (v >= 0 && v <= 4) ++counts[v];
    }
    out->notes.push_back("DQF: " + std::to_string(counts[0]) + " good, " + std::to_string(counts[1]) +
                         " conditionally usable, " + std::to_string(counts[2]) + " out of range, " +
                         std::to_string(counts[3]) + " no value, " + std::to_string(counts[4]) +
                         " focal plane temperature exceeded (pixels kept as stored)");
  }
  return image;
}

}  // namespace

namespace {

ImageInput Read(const NetcdfFile& f, const ReadOptions& options) {
  ImageInput out;
  out.format = "GOES-R ABI netCDF";
  out.files = {f.source()};
  // platform_ID "G16" .. "G19" (PUG 5.0.2); kept as given when it is another.
  const std::string id = f.TextAttribute(NC_GLOBAL, "platform_ID");
  out.platform = id.size() == 3 && id[0] == 'G' && std::isdigit(static_cast<unsigned char>(id[1])) &&
                         std::isdigit(static_cast<unsigned char>(id[2]))
                     ? "GOES-" + id.substr(1)
                     : id.substr(0, 64);
  out.instrument = "ABI";
  try {  // the slot: the scan's start, as the file names it (nothing when the attribute is absent or no time)
    const std::string start = f.TextAttribute(NC_GLOBAL, "time_coverage_start");
    if (!start.empty()) out.slot_utc = UtcTime::Parse(start);
  } catch (const std::invalid_argument&) {
  }
  ImageMetadata m;
  m.source = f.source();
  const char* data_name = f.FindVariable("Rad") ? "Rad" : "CMI";
  const int data = f.Variable(data_name, "the ABI radiance (L1b Rad) or cloud and moisture imagery (L2 CMI)");
  const auto shape = f.Shape(data);
  const Axis x = ReadAxis(f, "x"), y = ReadAxis(f, "y");
  if (shape.size() != 2 || shape[0] != y.size || shape[1] != x.size)
    throw InputError(f.source() + ": variable '" + data_name + "' must be (y, x) = (" + std::to_string(y.size) + ", " +
                     std::to_string(x.size) + ")");
  if (static_cast<std::uint64_t>(shape[0]) * shape[1] > kMaxImagePixels || shape[0] < 1 || shape[1] < 1)
    throw InputError(f.source() + ": " + std::to_string(shape[1]) + " x " + std::to_string(shape[0]) +
                     " pixels: outside 1 to the limit of " + std::to_string(kMaxImagePixels));
  m.width_px = static_cast<int>(shape[1]);
  m.height_px = static_cast<int>(shape[0]);
  ReadProjection(f, x, y, &m, &out);
  ReadBandAndTime(f, &m, &out);
  std::optional<std::vector<LineSpans>> wanted;
  if (options.wanted) wanted = options.wanted(m);
  out.image = ReadPixels(f, data, data_name, m.height_px, m.width_px, wanted ? &*wanted : nullptr, &out);
  out.metadata = m;
  return out;
}

}  // namespace

ImageInput ReadGoesNetcdf(const std::filesystem::path& path, const ReadOptions& options) {
  return OnNetcdfThread([&] { return Read(NetcdfFile(path), options); });
}

ImageInput ReadGoesNetcdfMemory(std::vector<unsigned char> bytes, const std::string& source) {
  return OnNetcdfThread([&] { return Read(NetcdfFile(bytes, source), {}); });
}

}  // namespace limbus::internal
