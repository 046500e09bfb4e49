#include "viewer/layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "limbus/conventions.h"

namespace limbus::app {

std::array<double, 4> PixelRect::VtkViewport(int window_width, int window_height) const {
  const double w = window_width, h = window_height;
  return {x0 / w, 1.0 - y1 / h, x1 / w, 1.0 - y0 / h};
}

const PixelRect* ViewLayout::Find(const std::string& name) const {
  for (const auto& v : viewports)
    if (v.name == name) return &v.rect;
  return nullptr;
}

namespace {

// The largest rectangle of the image's aspect ratio inside `region`, centred.
PixelRect FitAspect(const PixelRect& region, int cols, int rows) {
  const double s = std::min(region.width() / static_cast<double>(cols), region.height() / static_cast<double>(rows));
  const int w = std::max(1, static_cast<int>(std::floor(s * cols))),
            h = std::max(1, static_cast<int>(std::floor(s * rows)));
  const int x0 = region.x0 + (region.width() - w) / 2, y0 = region.y0 + (region.height() - h) / 2;
  return {x0, y0, x0 + w, y0 + h};
}

double Area(const PixelRect& r) { return static_cast<double>(r.width()) * r.height(); }

}  // namespace

ViewLayout LayoutDiskView(int width_px, int height_px, int image_cols, int image_rows, int insets) {
  const int cols = std::max(1, image_cols), rows = std::max(1, image_rows);
  ViewLayout layout;
  layout.font_px = std::clamp(static_cast<int>(std::lround(std::min(width_px, height_px) / 48.0)), 9, 28);
  const int inset_h = insets > 0 ? std::clamp(height_px * 18 / 100, 48, height_px / 4) : 0;
  const int top_h = height_px - inset_h;
  // Panels to the right, or below: whichever leaves the larger image.
  const int side_w = std::clamp(width_px * 32 / 100, std::min(260, width_px / 2), width_px / 2);
  const int below_h = std::clamp(top_h * 30 / 100, std::min(180, top_h / 2), top_h / 2);
  const PixelRect side_image = FitAspect({0, 0, width_px - side_w, top_h}, cols, rows);
  const PixelRect below_image = FitAspect({0, 0, width_px, top_h - below_h}, cols, rows);
  const bool side = Area(side_image) >= Area(below_image);
  // The image against the left (or top) edge; the panels take all the rest.
  PixelRect image = side ? side_image : below_image;
  if (side) {
    image.x1 -= image.x0, image.x0 = 0;
  } else {
    image.y1 -= image.y0, image.y0 = 0;
  }
  layout.viewports.push_back({"image", image});
  if (side) {  // text, legend, chart stacked top to bottom in the right column
    const int x0 = image.x1, t = top_h * 45 / 100, l = top_h * 66 / 100;
    layout.viewports.push_back({"text", {x0, 0, width_px, t}});
    layout.viewports.push_back({"legend", {x0, t, width_px, l}});
    layout.viewports.push_back({"chart", {x0, l, width_px, top_h}});
  } else {  // side by side in the band below the image
    const int y0 = image.y1, t = width_px * 52 / 100, l = width_px * 70 / 100;
    layout.viewports.push_back({"text", {0, y0, t, top_h}});
    layout.viewports.push_back({"legend", {t, y0, l, top_h}});
    layout.viewports.push_back({"chart", {l, y0, width_px, top_h}});
  }
  for (int i = 0; i < insets; ++i)
    layout.viewports.push_back(
        {"inset" + std::to_string(i), {width_px * i / insets, top_h, width_px * (i + 1) / insets, height_px}});
  return layout;
}

ViewLayout LayoutSeriesView(int width_px, int height_px, int charts) {
  ViewLayout layout;
  layout.font_px = std::clamp(static_cast<int>(std::lround(std::min(width_px, height_px) / 60.0)), 9, 24);
  const int charts_h = height_px * 80 / 100;
  for (int i = 0; i < charts; ++i)
    layout.viewports.push_back(
        {"chart" + std::to_string(i), {0, charts_h * i / charts, width_px, charts_h * (i + 1) / charts}});
  layout.viewports.push_back({"text", {0, charts_h, width_px, height_px}});
  return layout;
}

ViewLayout LayoutTargetView(int width_px, int height_px) {
  ViewLayout layout;
  layout.font_px = std::clamp(static_cast<int>(std::lround(std::min(width_px, height_px) / 60.0)), 9, 28);
  layout.viewports.push_back({"overview", {0, 0, width_px / 2, height_px}});
  layout.viewports.push_back({"zoom", {width_px / 2, 0, width_px, height_px}});
  return layout;
}

std::string LayoutJson(const ViewLayout& layout, int width_px, int height_px) {
  nlohmann::ordered_json j;
  j["format"] = "limbus-view-layout";
  j["window"] = {width_px, height_px};
  j["rect"] = "[x0, y0, x1, y1] in pixels, x right and y down from the top-left corner, x1 and y1 excluded";
  nlohmann::ordered_json v = nlohmann::ordered_json::array();
  for (const auto& n : layout.viewports)
    v.push_back({{"name", n.name}, {"rect", {n.rect.x0, n.rect.y0, n.rect.x1, n.rect.y1}}});
  j["viewports"] = v;
  return j.dump(2) + "\n";
}

std::vector<std::string> WrapLines(const std::vector<std::string>& lines, int columns) {
  const auto width = static_cast<std::size_t>(std::max(columns, 8));
  std::vector<std::string> out;
  for (const std::string& line : lines) {
    std::string rest = line;
    bool first = true;
    while (true) {
      const std::string prefix = first ? "" : "  ";
      const std::size_t room = width - prefix.size();
      if (rest.size() <= room) {
        out.push_back(prefix + rest);
        break;
      }
      std::size_t cut = rest.rfind(' ', room);
      if (cut == std::string::npos || cut == 0) cut = room;
      out.push_back(prefix + rest.substr(0, cut));
      rest = rest.substr(cut);
      while (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
      first = false;
      if (rest.empty()) break;
    }
  }
  return out;
}

int TextColumns(const PixelRect& rect, int font_px) {
  return static_cast<int>((rect.width() - 12) / (0.65 * std::max(font_px, 1)));
}

int FitTextToRect(const std::vector<std::string>& lines, const PixelRect& rect, int font_px,
                  std::vector<std::string>* wrapped) {
  // A line is about 1.2 of the font size high.
  for (int f = std::max(font_px, 7); f >= 7; --f) {
    *wrapped = WrapLines(lines, TextColumns(rect, f));
    if (1.2 * f * static_cast<double>(wrapped->size()) + 8 <= rect.height()) return f;
  }
  return 7;
}

double DrawnPositionAngleRad(const Eigen::Vector2d& offset_px, bool half_turn) {
  // Line 0 at the top: counter-clockwise as drawn is -y; half a turn round, +y and -x.
  return half_turn ? std::atan2(offset_px.y(), -offset_px.x()) : std::atan2(-offset_px.y(), offset_px.x());
}

std::vector<InsetSpot> SpreadInsets(const std::vector<Eigen::Vector2d>& kept_px, const Eigen::Vector2d& centre_px,
                                    int count, bool half_turn) {
  const std::size_t n = kept_px.size();
  if (n == 0 || count <= 0) return {};
  std::vector<double> angle(n);
  for (std::size_t i = 0; i < n; ++i) angle[i] = DrawnPositionAngleRad(kept_px[i] - centre_px, half_turn);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return angle[a] < angle[b]; });
  // Start the arc after its largest gap (the wrap-around gap included).
  std::size_t start = 0;
  double widest = -1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double next = k + 1 < n ? angle[order[k + 1]] : angle[order[0]] + 2 * kPi;
    if (next - angle[order[k]] > widest) widest = next - angle[order[k]], start = (k + 1) % n;
  }
  std::vector<InsetSpot> spots;
  for (int i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>((static_cast<double>(i) + 0.5) / count * static_cast<double>(n));
    const std::size_t p = order[(start + std::min(k, n - 1)) % n];
    char label[48];
    std::snprintf(label, sizeof label, "PA %.0f deg", DegFromRad(angle[p]));
    spots.push_back({label, kept_px[p]});
  }
  return spots;
}

}  // namespace limbus::app
