#pragma once
// Private to radiomap_render: 2-D drawing with OpenCV (top-down maps and charts), colour maps, atomic output.
// Everything here is deterministic: fixed fonts (Hershey), fixed colour tables, no randomness.
#include <array>
#include <cstdint>
#include <string>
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

/// Text helpers (Hershey simplex, anti-aliased).
void text(cv::Mat& img, const std::string& s, cv::Point org, double scale = 0.5, cv::Scalar colour = {0, 0, 0},
          int thickness = 1);
cv::Size text_size(const std::string& s, double scale = 0.5, int thickness = 1);

/// A top-down map panel with margins for title, axes and legends.
class MapCanvas {
 public:
  static constexpr int kLeft = 80, kRight = 270, kTop = 56, kBottom = 64;
  /// The panel shows [min, max] (map metres). The scale is an integer multiple (or fraction) of the grid's
  /// pixels so that the panel's longer side is within [min_px, max_px].
  MapCanvas(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double resolution_m, const MapStyle& style);

  cv::Mat& image() { return img_; }
  double px_per_m() const { return ppm_; }
  cv::Point2d to_px(double x, double y) const;
  cv::Point to_pxi(double x, double y) const;
  /// Map coordinates of the centre of panel pixel (u, v) (image coordinates).
  Eigen::Vector2d to_map(int u, int v) const;
  cv::Rect panel() const { return panel_; }
  Eigen::Vector2d min() const { return min_; }
  Eigen::Vector2d max() const { return max_; }

  /// Occupancy background: unknown white, free light grey, occupied dark grey.
  void draw_free_space(const FreeSpaceGrid& grid);
  /// Fill free cells that have a value with colour_of(value) (values NaN are left as they are).
  template <class F>
  void draw_raster(const Raster& r, const FreeSpaceGrid& grid, F colour_of) {
    for (int v = panel_.y; v < panel_.y + panel_.height; ++v)
      for (int u = panel_.x; u < panel_.x + panel_.width; ++u) {
        const Eigen::Vector2d p = to_map(u, v);
        const int i = r.geometry.col_of(p.x()), j = r.geometry.row_of(p.y());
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
  void draw_frame(const std::string& title, const std::string& subtitle);
  /// Vertical colour bar in the right margin: label (with unit), range, viridis.
  void draw_colorbar(const std::string& label, double lo, double hi, int y_top);
  /// Categorical legend entries in the right margin starting at y_top; returns the y below it.
  struct LegendItem {
    cv::Scalar colour;
    std::string label;
    char shape = 's';  ///< 's' filled square, 'o' circle, 'l' line, '^' triangle, '*' star, '.' dot
  };
  int draw_legend(const std::vector<LegendItem>& items, int y_top);

 private:
  cv::Mat img_;
  cv::Rect panel_;
  Eigen::Vector2d min_, max_;
  double ppm_ = 1.0;
};

/// Draws a marker of `shape` (as LegendItem::shape) centred at p.
void marker(cv::Mat& img, cv::Point p, char shape, int size, cv::Scalar colour);

/// Writes an RGB (BGR cv::Mat) PNG and its sidecar JSON atomically; fills the ViewResult paths and size.
ViewResult publish(const cv::Mat& bgr_image, nlohmann::json sidecar, const std::string& png_path,
                   const std::string& kind);

nlohmann::json to_json(const InterpolationConfig& c);
nlohmann::json to_json(const GridGeometry& g);

}  // namespace radiomap::render::detail
