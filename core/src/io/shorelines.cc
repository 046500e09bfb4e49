#include "limbus/io/shorelines.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include <gmt/gmt.h>

#include "io/netcdf_thread.h"
#include "limbus/common/errors.h"

namespace limbus {

namespace {

// GMT's messages of the session running (on the netCDF thread: io/netcdf_thread.h).
thread_local std::string gmt_messages;

int CollectMessage(FILE*, const char* message) {
  gmt_messages += message;
  return 0;
}

class GmtSession {
 public:
  GmtSession() {
    gmt_messages.clear();
    // NOHISTORY: GMT would otherwise write gmt.history into the working directory.
    api_ = GMT_Create_Session("limbus", GMT_PAD_DEFAULT,
                              GMT_SESSION_EXTERNAL | GMT_SESSION_NOEXIT | GMT_SESSION_COLMAJOR | GMT_SESSION_NOHISTORY,
                              CollectMessage);
    if (!api_) throw InputError("GMT: cannot start a session (libgmt): " + gmt_messages);
  }
  ~GmtSession() { GMT_Destroy_Session(api_); }
  GmtSession(const GmtSession&) = delete;
  GmtSession& operator=(const GmtSession&) = delete;
  void* api() const { return api_; }

  // Runs `module` with `args` and its output into a virtual file of `family`; returns the object.
  void* Run(const char* module, const std::string& args, unsigned family, unsigned geometry) {
    char name[GMT_VF_LEN] = {0};
    if (GMT_Open_VirtualFile(api_, family, geometry,
                             static_cast<unsigned>(GMT_OUT) | static_cast<unsigned>(GMT_IS_REFERENCE), nullptr,
                             name) != GMT_NOERROR)
      throw InputError(std::string("GMT: cannot open a virtual file for ") + module + ": " + gmt_messages);
    std::string command = args + " ->" + name;
    if (family == GMT_IS_GRID) command = args + " -G" + name;
    const int rc = GMT_Call_Module(api_, module, GMT_MODULE_CMD, command.data());
    void* data = rc == GMT_NOERROR ? GMT_Read_VirtualFile(api_, name) : nullptr;
    GMT_Close_VirtualFile(api_, name);
    if (!data)
      throw InputError(std::string("GMT ") + module + " " + args +
                       " failed (are the GSHHG shorelines installed? Debian: gmt-gshhg-high): " + gmt_messages);
    return data;
  }

 private:
  void* api_ = nullptr;
};

std::string Region(const Eigen::Vector4d& box) {
  char text[160];
  std::snprintf(text, sizeof text, "-R%.6f/%.6f/%.6f/%.6f", box[0], box[1], std::max(-90.0, box[2]),
                std::min(90.0, box[3]));
  return text;
}

int LevelFromHeader(const char* header) {
  const char* at = header ? std::strstr(header, "Level ") : nullptr;
  return at ? std::atoi(at + 6) : 1;
}

// Joins pieces whose end is another's start (GMT cuts the coasts at its bins).
std::vector<Shoreline> JoinPieces(std::vector<Shoreline> pieces) {
  const auto key = [](const Eigen::Vector2d& p) {
    return std::make_pair(std::llround(p.x() * 1e6), std::llround(p.y() * 1e6));
  };
  std::multimap<std::pair<long long, long long>, size_t> starts;
  for (size_t i = 0; i < pieces.size(); ++i)
    if (!pieces[i].closed) starts.emplace(key(pieces[i].lon_lat_deg.front()), i);
  std::vector<bool> used(pieces.size(), false);
  std::vector<Shoreline> joined;
  for (size_t i = 0; i < pieces.size(); ++i) {
    if (used[i]) continue;
    used[i] = true;
    Shoreline line = std::move(pieces[i]);
    while (!line.closed) {
      auto [first, last] = starts.equal_range(key(line.lon_lat_deg.back()));
      auto next = std::find_if(first, last,
                               [&](const auto& e) { return !used[e.second] && pieces[e.second].level == line.level; });
      if (next == last) break;
      const Shoreline& piece = pieces[next->second];
      used[next->second] = true;
      line.lon_lat_deg.insert(line.lon_lat_deg.end(), piece.lon_lat_deg.begin() + 1, piece.lon_lat_deg.end());
      line.closed = key(line.lon_lat_deg.front()) == key(line.lon_lat_deg.back());
    }
    joined.push_back(std::move(line));
  }
  return joined;
}

std::vector<Shoreline> ReadShorelinesOnThisThread(const ShorelineQuery& query) {
  GmtSession gmt;
  std::ostringstream args;
  args << Region(query.box_deg) << " -D" << query.resolution << " -W -M -A" << query.min_area_km2 << "/1/"
       << query.max_level;
  auto* data = static_cast<GMT_DATASET*>(gmt.Run("coast", args.str(), GMT_IS_DATASET, GMT_IS_LINE));
  std::vector<Shoreline> pieces;
  for (uint64_t t = 0; t < data->n_tables; ++t)
    for (uint64_t s = 0; s < data->table[t]->n_segments; ++s) {
      const GMT_DATASEGMENT* seg = data->table[t]->segment[s];
      if (seg->n_rows < 2) continue;
      Shoreline line;
      line.level = LevelFromHeader(seg->header);
      for (uint64_t r = 0; r < seg->n_rows; ++r) line.lon_lat_deg.emplace_back(seg->data[0][r], seg->data[1][r]);
      line.closed = (line.lon_lat_deg.front() - line.lon_lat_deg.back()).norm() < 1e-7;
      pieces.push_back(std::move(line));
    }
  return JoinPieces(std::move(pieces));
}

LandMask ReadLandMaskOnThisThread(const Eigen::Vector4d& box_deg, double lon_step_deg, double lat_step_deg,
                                  char resolution) {
  if (!(lon_step_deg > 0.0) || !(lat_step_deg > 0.0)) throw InputError("land mask: the grid steps must be > 0 degrees");
  GmtSession gmt;
  std::ostringstream args;
  args.precision(10);
  // Pixel registration; water 0, land 1, lake 0, island in a lake 1, pond 0.
  args << Region(box_deg) << " -I" << lon_step_deg << "/" << lat_step_deg << " -r -D" << resolution << " -N0/1/0/1/0";
  auto* grid = static_cast<GMT_GRID*>(gmt.Run("grdlandmask", args.str(), GMT_IS_GRID, GMT_IS_SURFACE));
  const GMT_GRID_HEADER* h = grid->header;
  LandMask mask;
  mask.cols = static_cast<int>(h->n_columns);
  mask.rows = static_cast<int>(h->n_rows);
  mask.lon_step_deg = h->inc[0];
  mask.lat_step_deg = h->inc[1];
  mask.lon0_deg = h->wesn[0] + 0.5 * h->inc[0];
  mask.lat0_deg = h->wesn[2] + 0.5 * h->inc[1];
  mask.land.resize(static_cast<size_t>(mask.cols) * static_cast<size_t>(mask.rows));
  // GMT's grids run north to south, with a pad on every side.
  for (int row = 0; row < mask.rows; ++row)
    for (int col = 0; col < mask.cols; ++col) {
      const uint64_t at = GMT_Get_Index(gmt.api(), const_cast<GMT_GRID_HEADER*>(h), row, col);
      mask.land[static_cast<size_t>(mask.rows - 1 - row) * static_cast<size_t>(mask.cols) + static_cast<size_t>(col)] =
          grid->data[at] > 0.5f ? 1 : 0;
    }
  return mask;
}

}  // namespace

std::vector<Shoreline> ReadShorelines(const ShorelineQuery& query) {
  return internal::OnNetcdfThread([&] { return ReadShorelinesOnThisThread(query); });
}

bool LandMask::IsLand(double lon_deg, double lat_deg) const {
  // The longitude within the grid's turn [lon0 - step / 2, lon0 + 360 - step / 2).
  lon_deg = lon0_deg - 0.5 * lon_step_deg +
            std::fmod(std::fmod(lon_deg - lon0_deg + 0.5 * lon_step_deg, 360.0) + 360.0, 360.0);
  const long i = std::lround((lon_deg - lon0_deg) / lon_step_deg), j = std::lround((lat_deg - lat0_deg) / lat_step_deg);
  if (i < 0 || j < 0 || i >= cols || j >= rows) return false;
  return land[static_cast<size_t>(j) * static_cast<size_t>(cols) + static_cast<size_t>(i)] != 0;
}

std::string ShorelineSourceDescription(char resolution) {
  unsigned major = 0, minor = 0, patch = 0;
  GMT_Get_Version(nullptr, &major, &minor, &patch);
  return std::string("GSHHG (resolution ") + resolution + ") through GMT " + std::to_string(major) + "." +
         std::to_string(minor) + "." + std::to_string(patch) + " coast/grdlandmask";
}

LandMask ReadLandMask(const Eigen::Vector4d& box_deg, double lon_step_deg, double lat_step_deg, char resolution) {
  return internal::OnNetcdfThread(
      [&] { return ReadLandMaskOnThisThread(box_deg, lon_step_deg, lat_step_deg, resolution); });
}

}  // namespace limbus
