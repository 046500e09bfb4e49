// Where each part of a view goes, computed from the output size and the
// image's shape alone (no VTK, so tests check the composition directly): the
// image in a viewport of its own aspect ratio, the text, legend and chart in
// panels beside or below it (whichever leaves the image larger), a row of
// magnified limb insets along the bottom. No panel overlaps the image.
//
// Rectangles are in pixels of the window or screenshot, x to the right and y
// down from its top-left corner (as in the PNG), [x0, x1) x [y0, y1).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/geometry/conic.h"

namespace limbus::app {

struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool Intersects(const PixelRect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  // VTK's normalised viewport (xmin, ymin, xmax, ymax), y up from the bottom.
  std::array<double, 4> VtkViewport(int window_width, int window_height) const;
};

struct NamedViewport {
  std::string name;  // "image", "text", "legend", "chart", "inset0", "inset1", ...
  PixelRect rect;
};

struct ViewLayout {
  std::vector<NamedViewport> viewports;
  int font_px = 12;  // panel text size, from the output size
  const PixelRect* Find(const std::string& name) const;
};

// The disk view of an image of `image_cols` x `image_rows` in a window of
// `width_px` x `height_px` with `insets` magnified insets (0: no inset row).
ViewLayout LayoutDiskView(int width_px, int height_px, int image_cols, int image_rows, int insets);

// The series view: `charts` charts ("chart0", ...) stacked top to bottom over
// four fifths of the height, the text below them.
ViewLayout LayoutSeriesView(int width_px, int height_px, int charts);

// The target view: the 3-D overview on the left half, the zoom on the right.
ViewLayout LayoutTargetView(int width_px, int height_px);

// {"window": [w, h], "viewports": [{"name": ..., "rect": [x0, y0, x1, y1]}, ...]}
std::string LayoutJson(const ViewLayout& layout, int width_px, int height_px);

// Lines broken at spaces (a word longer than `columns` is cut) so that none
// is longer than `columns` characters; continuation lines start with two spaces.
std::vector<std::string> WrapLines(const std::vector<std::string>& lines, int columns);

// How many characters of a monospaced font of `font_px` fit across `rect`
// (a glyph is about 0.65 of the font size wide in VTK's Courier).
int TextColumns(const PixelRect& rect, int font_px);

// The font size (at most `font_px`, at least 7) at which `lines`, wrapped to
// the rectangle's width in a monospaced font, fit its height (at 7 they may
// still overflow); `wrapped` gets the lines as they will be drawn.
int FitTextToRect(const std::vector<std::string>& lines, const PixelRect& rect, int font_px,
                  std::vector<std::string>* wrapped);

// Where the magnified insets look: up to `count` kept points spread evenly
// along the part of the limb the points cover (in the order of position angle
// about `centre_px`, starting after the largest gap), each labelled with its
// position angle (deg, counter-clockwise from the image's +column axis, as
// the residual chart's axis). Points of any flag when none is kept; none when
// there are no points.
struct InsetSpot {
  std::string label;
  Eigen::Vector2d centre_px;
};
std::vector<InsetSpot> SpreadInsets(const std::vector<Eigen::Vector2d>& kept_px, const Eigen::Vector2d& centre_px,
                                    int count, bool half_turn = false);

// The position angle of a point `offset_px` from the centre as drawn:
// counter-clockwise from the drawn +column axis, in (-pi, pi]; `half_turn`: the
// image drawn half a turn round (DiskSceneInput::half_turn), so as drawn is
// the stored offset turned by pi.
double DrawnPositionAngleRad(const Eigen::Vector2d& offset_px, bool half_turn);

}  // namespace limbus::app
