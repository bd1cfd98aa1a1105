#pragma once
// Private to radiomap_render: 2-D drawing with OpenCV (top-down maps and charts), colour maps, atomic output.
// Everything here is deterministic: fixed fonts (Hershey), fixed colour tables, no randomness.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "radiomap/radio/radio_map.hpp"
#include "radiomap/render/colormap.hpp"
#include "radiomap/render/views.hpp"

namespace radiomap::render::detail {

using render::category;
using render::Rgb;
using render::viridis;
using render::viridis_inverse;

cv::Scalar bgr(const Rgb& c);
inline cv::Scalar bgr(int r, int g, int b) { return cv::Scalar(b, g, r); }

/// "Nice" tick step (1, 2 or 5 x 10^k) for a span and a wanted number of ticks.
double nice_step(double span, int wanted);
std::string fmt(double v, int decimals);

/// A short AP label: the SSID and the last two bytes of the MAC ("mine-net 00:07"), or "(hidden) 00:07"; a
/// temporary AP gets " (temp.)". The 2-D maps and the 3-D view label APs with it.
std::string short_ap_label(const ApMarker& a);

/// Text helpers (Hershey simplex, anti-aliased). No text is drawn smaller than kMinTextScale (smaller scales are
/// raised to it, in text(), text_size(), wrap_text() and LabelPlacer alike), so every view can state the smallest
/// text it holds: min_text_cap_px(), the cap height of "H" at that scale. The report sizes its figures on the
/// page from it (text >= 7 pt in the PDF).
constexpr double kMinTextScale = 0.4;
int min_text_cap_px();
void text(cv::Mat& img, const std::string& s, cv::Point org, double scale = 0.5, cv::Scalar colour = {0, 0, 0},
          int thickness = 1);
cv::Size text_size(const std::string& s, double scale = 0.5, int thickness = 1);

/// Splits `s` at spaces into lines no wider than max_px at `scale` (a single word wider than that stays whole).
std::vector<std::string> wrap_text(const std::string& s, int max_px, double scale = 0.42);

/// Places text labels so that their boxes never overlap each other, the blocked areas (markers, legends) or leave
/// the bounds: for each label, candidate boxes around its anchor (8 directions on rings of growing radius) are
/// tried in a fixed order and the first free one is taken; a label moved off its first ring gets a thin leader
/// line to its anchor. A label with no free candidate is not drawn (counted in hidden()). Deterministic.
class LabelPlacer {
 public:
  struct Placed {
    std::string text;
    cv::Rect box;  ///< [px] the text's box (image coordinates), halo included
    cv::Point anchor;
  };
  explicit LabelPlacer(cv::Rect bounds) : bounds_(bounds) {}
  /// An area labels must keep clear of (a marker, a legend).
  void block(const cv::Rect& r) { blocked_.push_back(r); }
  /// Draws `s` near `anchor` (white halo, then `colour`); false when there was no room.
  /// `leader`: draw the leader line of a displaced label (off for a label that names a line, not a point).
  bool place(cv::Mat& img, cv::Point anchor, const std::string& s, cv::Scalar colour, double scale = 0.42,
             int max_radius_px = 90, bool leader = true);
  const std::vector<Placed>& placed() const { return placed_; }
  std::size_t hidden() const { return hidden_; }
  /// {"placed": [{"text", "box_px": [x, y, w, h], "anchor_px": [u, v]}], "hidden": n}
  nlohmann::json to_json() const;

 private:
  cv::Rect bounds_;
  std::vector<cv::Rect> blocked_;
  std::vector<Placed> placed_;
  std::size_t hidden_ = 0;
};

/// A top-down map panel with margins for title, axes and legends.
class MapCanvas {
 public:
  static constexpr int kLeft = MapFrame::kLeft, kRight = MapFrame::kRight, kTop = MapFrame::kTop,
                       kBottom = MapFrame::kBottom;
  /// The panel shows [min, max] (map metres). The scale is an integer multiple (or fraction) of the grid's
  /// pixels so that the panel's longer side is within [min_px, max_px].
  /// `header_lines`: text lines under the title (the subtitle and, e.g., an overlay's verdict), each 18 px.
  MapCanvas(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double resolution_m, const MapStyle& style,
            int header_lines = 1);

  cv::Mat& image() { return img_; }
  double px_per_m() const { return ppm_; }
  cv::Point2d to_px(double x, double y) const;
  cv::Point to_pxi(double x, double y) const;
  /// Map coordinates of the centre of panel pixel (u, v) (image coordinates).
  Eigen::Vector2d to_map(int u, int v) const;
  cv::Rect panel() const { return panel_; }
  Eigen::Vector2d min() const { return min_; }
  Eigen::Vector2d max() const { return max_; }

  /// The grid column of each panel pixel column and the grid row of each panel pixel row (to_map() is separable:
  /// its x depends on u only, its y on v only), so that a raster is drawn without a to_map() per pixel.
  void cells_of_pixels(const GridGeometry& g, std::vector<int>& col, std::vector<int>& row) const;
  /// Occupancy background: unknown white, free light grey, occupied dark grey.
  void draw_free_space(const FreeSpaceGrid& grid);
  /// Fill free cells that have a value with colour_of(value) (values NaN are left as they are).
  template <class F>
  void draw_raster(const Raster& r, const FreeSpaceGrid& grid, F colour_of) {
    std::vector<int> col, row;
    cells_of_pixels(r.geometry, col, row);
    for (int v = panel_.y; v < panel_.y + panel_.height; ++v)
      for (int u = panel_.x; u < panel_.x + panel_.width; ++u) {
        const int i = col[u - panel_.x], j = row[v - panel_.y];
        if (!r.geometry.contains(i, j)) continue;
        if (!grid.is_free(i, j)) continue;
        const float val = r.at(i, j);
        if (val != val) continue;
        const Rgb c = colour_of(val);
        img_.at<cv::Vec3b>(v, u) = cv::Vec3b(c[2], c[1], c[0]);
      }
  }
  void draw_cloud(const std::vector<Eigen::Vector3f>& pts, cv::Scalar colour);
  void draw_trajectory(const Trajectory& t, cv::Scalar colour, int thickness);
  void draw_points(const std::vector<Eigen::Vector2d>& pts, cv::Scalar colour, int radius);
  /// Title, axes with ticks in metres, frame, scale bar, north arrow. Call last (on top of the data).
  /// The subtitle may hold several lines separated by '\n' (at most the header_lines given to the constructor;
  /// each line is wrapped to the image width).
  void draw_frame(const std::string& title, const std::string& subtitle, cv::Scalar title_colour = {0, 0, 0});
  /// Vertical colour bar in the right margin: label (with unit), range, viridis.
  /// `marks`: levels drawn as lines across the bar with a label (e.g. {-67, "-67 voice"}).
  void draw_colorbar(const std::string& label, double lo, double hi, int y_top,
                     const std::vector<std::pair<double, std::string>>& marks = {});
  /// Categorical legend entries in the right margin starting at y_top; returns the y below it.
  struct LegendItem {
    cv::Scalar colour;
    std::string label;
    /// 's' filled square, 'o' circle, 'l' line, '^' triangle, '*' star, '.' dot, 'r' ring, 'd' fixed AP (filled
    /// diamond), 'D' temporary AP (hollow dashed diamond), 'x' cross, ' ' text only
    char shape = 's';
  };
  /// Width [px] a legend label may take before it is wrapped.
  static constexpr int kLegendTextPx = kRight - 44;
  int draw_legend(const std::vector<LegendItem>& items, int y_top);

 private:
  cv::Mat img_;
  cv::Rect panel_;
  Eigen::Vector2d min_, max_;
  double ppm_ = 1.0;
  int header_lines_ = 1;
  std::string part_label_;  ///< MapStyle::part_label, shown after the title
};

/// Draws a marker of `shape` (as LegendItem::shape) centred at p.
void marker(cv::Mat& img, cv::Point p, char shape, int size, cv::Scalar colour);

/// Writes an RGB (BGR cv::Mat) PNG and its sidecar JSON atomically; fills the ViewResult paths and size.
/// `text_cap_px`: the cap height of the smallest text in the image (the Hershey helpers' unless a view draws
/// other text, as the 3-D view does with VTK's).
ViewResult publish(const cv::Mat& bgr_image, nlohmann::json sidecar, const std::string& png_path,
                   const std::string& kind, int text_cap_px = min_text_cap_px());

nlohmann::json to_json(const InterpolationConfig& c);
nlohmann::json to_json(const GridGeometry& g);

}  // namespace radiomap::render::detail
