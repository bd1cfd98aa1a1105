// 2-D drawing helpers (OpenCV) shared by the map views and the charts.
#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "png_codec.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/io/file_writer.hpp"

namespace radiomap::render::detail {
namespace {
// Viridis anchors at t = k/8 (matplotlib's table), interpolated linearly.
constexpr double kViridis[9][3] = {{68, 1, 84},    {71, 44, 122}, {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                                   {39, 173, 129}, {92, 200, 99}, {170, 220, 50}, {253, 231, 37}};

std::array<Rgb, 256> make_lut() {
  std::array<Rgb, 256> lut{};
  for (int k = 0; k < 256; ++k) {
    const double t = k / 255.0 * 8.0;
    const int a = std::min(7, static_cast<int>(t));
    const double f = t - a;
    for (int c = 0; c < 3; ++c)
      lut[k][c] = static_cast<std::uint8_t>(std::lround(kViridis[a][c] * (1 - f) + kViridis[a + 1][c] * f));
  }
  return lut;
}
const std::array<Rgb, 256>& lut() {
  static const auto l = make_lut();
  return l;
}
}  // namespace

}  // namespace radiomap::render::detail

namespace radiomap::render {
using detail::lut;
Rgb viridis(double t) {
  if (!(t >= 0)) t = 0;
  if (t > 1) t = 1;
  return lut()[static_cast<std::size_t>(std::lround(t * 255.0))];
}

double viridis_inverse(const Rgb& rgb, double lo, double hi) {
  int best = 0;
  long best_d = -1;
  for (int k = 0; k < 256; ++k) {
    long d = 0;
    for (int c = 0; c < 3; ++c) d += (long(lut()[k][c]) - rgb[c]) * (long(lut()[k][c]) - rgb[c]);
    if (best_d < 0 || d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return lo + (hi - lo) * best / 255.0;
}

Rgb category(int k) {
  static const Rgb c[] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
                          {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return c[((k % 10) + 10) % 10];
}
}  // namespace radiomap::render

namespace radiomap::render::detail {

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c[2], c[1], c[0]); }

double nice_step(double span, int wanted) {
  if (!(span > 0)) return 1.0;
  const double raw = span / std::max(1, wanted);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0" || s == "-0.0" || s == "-0.00") s = s.substr(1);
  return s;
}

/// A short AP label: the SSID and the last two bytes of the MAC ("mine-net 00:07"), or "(hidden) 00:07".
std::string short_ap_label(const ApMarker& a) {
  const std::string mac = format_mac(a.mac);
  std::string ssid = a.label.substr(0, a.label.rfind(' '));
  if (ssid.empty() || ssid == a.label) ssid = "(hidden)";
  if (ssid == "<hidden>") ssid = "(hidden)";
  return ssid + " " + mac.substr(mac.size() - 5) + (a.temporary ? " (temp.)" : "");
}

void text(cv::Mat& img, const std::string& s, cv::Point org, double scale, cv::Scalar colour, int thickness) {
  cv::putText(img, s, org, cv::FONT_HERSHEY_SIMPLEX, std::max(scale, kMinTextScale), colour, thickness, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale, int thickness) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, std::max(scale, kMinTextScale), thickness, &base);
}

int min_text_cap_px() { return text_size("H", kMinTextScale, 1).height; }
}  // namespace radiomap::render::detail
namespace radiomap::render {
int map_text_cap_px() { return detail::min_text_cap_px(); }
}  // namespace radiomap::render
namespace radiomap::render::detail {

MapCanvas::MapCanvas(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double resolution_m, const MapStyle& style,
                     int header_lines)
    : min_(min), max_(max), header_lines_(std::max(1, header_lines)), part_label_(style.part_label) {
  if (!(resolution_m > 0)) throw UsageError("map view: resolution must be > 0");
  if (style.crop) {
    min_ = min_.cwiseMax(style.crop_min);
    max_ = max_.cwiseMin(style.crop_max);
    if (!(max_.x() > min_.x()) || !(max_.y() > min_.y()))
      throw UsageError("map view: the crop [" + fmt(style.crop_min.x(), 1) + ", " + fmt(style.crop_min.y(), 1) +
                       "] .. [" + fmt(style.crop_max.x(), 1) + ", " + fmt(style.crop_max.y(), 1) +
                       "] m lies outside the map");
  }
  const double w_m = std::max(max_.x() - min_.x(), resolution_m), h_m = std::max(max_.y() - min_.y(), resolution_m);
  // The output scale is chosen apart from the computing cell (the raster is sampled at each pixel's centre).
  const double longest = std::max(w_m, h_m);
  constexpr double kMaxExplicitPx = 16384;
  if (style.width_px > 0) {
    const int panel_w = style.width_px - kLeft - kRight;
    if (panel_w < 50)
      throw UsageError("map view: --width " + std::to_string(style.width_px) +
                       " px leaves no room for the map (at least " + std::to_string(kLeft + kRight + 50) + " px)");
    ppm_ = panel_w / w_m;
  } else if (style.px_per_m > 0) {
    ppm_ = style.px_per_m;
  } else {
    ppm_ = MapStyle::kAutoPxPerM;
    if (longest * ppm_ < style.min_map_px) ppm_ = style.min_map_px / longest;
    if (longest * ppm_ > style.max_map_px) ppm_ = style.max_map_px / longest;
  }
  if (longest * ppm_ > kMaxExplicitPx)
    throw UsageError("map view: " + fmt(ppm_, 2) + " px/m makes the map " + fmt(longest * ppm_, 0) +
                     " px long (at most 16384): choose a smaller --px-per-m or --width");
  const int pw = std::max(1, static_cast<int>(std::lround(w_m * ppm_)));
  const int ph = std::max(1, static_cast<int>(std::lround(h_m * ppm_)));
  const int top = kTop + MapFrame::kHeaderLinePx * (header_lines_ - 1);
  panel_ = cv::Rect(kLeft, top, pw, ph);
  const int height = std::max(top + ph + kBottom, MapFrame::kMinHeight);
  img_ = cv::Mat(height, kLeft + pw + kRight, CV_8UC3, cv::Scalar(255, 255, 255));
}

cv::Point2d MapCanvas::to_px(double x, double y) const {
  return {panel_.x + (x - min_.x()) * ppm_, panel_.y + (max_.y() - y) * ppm_};
}
cv::Point MapCanvas::to_pxi(double x, double y) const {
  const auto p = to_px(x, y);
  return {static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y))};
}
Eigen::Vector2d MapCanvas::to_map(int u, int v) const {
  return {min_.x() + (u - panel_.x + 0.5) / ppm_, max_.y() - (v - panel_.y + 0.5) / ppm_};
}

void MapCanvas::cells_of_pixels(const GridGeometry& g, std::vector<int>& col, std::vector<int>& row) const {
  col.resize(static_cast<std::size_t>(panel_.width));
  row.resize(static_cast<std::size_t>(panel_.height));
  for (int u = 0; u < panel_.width; ++u) col[u] = g.col_of(to_map(panel_.x + u, panel_.y).x());
  for (int v = 0; v < panel_.height; ++v) row[v] = g.row_of(to_map(panel_.x, panel_.y + v).y());
}

void MapCanvas::draw_free_space(const FreeSpaceGrid& grid) {
  const auto& g = grid.geometry;
  std::vector<int> col, row;
  cells_of_pixels(g, col, row);
  for (int v = panel_.y; v < panel_.y + panel_.height; ++v)
    for (int u = panel_.x; u < panel_.x + panel_.width; ++u) {
      const int i = col[u - panel_.x], j = row[v - panel_.y];
      cv::Vec3b c(250, 250, 250);
      if (g.contains(i, j)) {
        const CellState s = grid.at(i, j);
        if (s == CellState::Free) c = cv::Vec3b(214, 214, 214);
        if (s == CellState::Occupied) c = cv::Vec3b(60, 60, 60);
      }
      img_.at<cv::Vec3b>(v, u) = c;
    }
}

void MapCanvas::draw_cloud(const std::vector<Eigen::Vector3f>& pts, cv::Scalar colour) {
  const cv::Vec3b c(static_cast<uchar>(colour[0]), static_cast<uchar>(colour[1]), static_cast<uchar>(colour[2]));
  for (const auto& p : pts) {
    const cv::Point q = to_pxi(p.x(), p.y());
    if (panel_.contains(q)) img_.at<cv::Vec3b>(q) = c;
  }
}

void MapCanvas::draw_trajectory(const Trajectory& t, cv::Scalar colour, int thickness) {
  std::vector<cv::Point> pts;
  for (const auto& p : t) {
    const auto q = to_px(p.T_map_robot.translation().x(), p.T_map_robot.translation().y());
    const cv::Point qi(static_cast<int>(std::lround(q.x * 16)), static_cast<int>(std::lround(q.y * 16)));
    if (pts.empty() || pts.back() != qi) pts.push_back(qi);
  }
  if (pts.size() < 2) return;
  cv::Mat roi = img_;
  cv::polylines(roi, std::vector<std::vector<cv::Point>>{pts}, false, colour, thickness, cv::LINE_AA, 4);
}

void MapCanvas::draw_points(const std::vector<Eigen::Vector2d>& pts, cv::Scalar colour, int radius) {
  for (const auto& p : pts) {
    const cv::Point q = to_pxi(p.x(), p.y());
    if (panel_.contains(q)) cv::circle(img_, q, radius, colour, cv::FILLED, cv::LINE_AA);
  }
}

void marker(cv::Mat& img, cv::Point p, char shape, int size, cv::Scalar colour) {
  switch (shape) {
    case 'o':
      cv::circle(img, p, size, colour, 2, cv::LINE_AA);
      break;
    case '^': {
      std::vector<cv::Point> tri = {{p.x, p.y - size}, {p.x - size, p.y + size}, {p.x + size, p.y + size}};
      cv::fillConvexPoly(img, tri, colour, cv::LINE_AA);
      cv::polylines(img, std::vector<std::vector<cv::Point>>{tri}, true, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      break;
    }
    case '*': {
      std::vector<cv::Point> star;
      for (int k = 0; k < 10; ++k) {
        const double a = -kPi / 2 + k * kPi / 5, r = k % 2 ? size * 0.45 : size;
        star.emplace_back(p.x + static_cast<int>(std::lround(r * std::cos(a))),
                          p.y + static_cast<int>(std::lround(r * std::sin(a))));
      }
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{star}, colour, cv::LINE_AA);
      cv::polylines(img, std::vector<std::vector<cv::Point>>{star}, true, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      break;
    }
    case 'x':
      cv::line(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, colour, 3, cv::LINE_AA);
      cv::line(img, {p.x - size, p.y + size}, {p.x + size, p.y - size}, colour, 3, cv::LINE_AA);
      break;
    case 'l':
      cv::line(img, {p.x - size, p.y}, {p.x + size, p.y}, colour, 3, cv::LINE_AA);
      break;
    case '.':
      cv::circle(img, p, std::max(2, size / 3), colour, cv::FILLED, cv::LINE_AA);
      break;
    case 'r':  // a small ring (a fingerprint): leaves the heatmap visible inside
      cv::circle(img, p, std::max(2, size / 3), colour, 1, cv::LINE_AA);
      break;
    case 'd':    // a fixed AP: a filled diamond, black outline, dark centre
    case 'D': {  // a temporary AP: a hollow diamond, dashed outline (black/white)
      const std::vector<cv::Point> dia = {{p.x, p.y - size}, {p.x + size, p.y}, {p.x, p.y + size}, {p.x - size, p.y}};
      if (shape == 'd') {
        cv::fillConvexPoly(img, dia, colour, cv::LINE_AA);
        cv::polylines(img, std::vector<std::vector<cv::Point>>{dia}, true, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        cv::circle(img, p, std::max(1, size / 4), cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
      } else {
        for (int k = 0; k < 4; ++k) {
          const cv::Point a = dia[k], b = dia[(k + 1) % 4];
          for (int t = 0; t < 4; ++t) {  // 4 dashes per side, alternately black and white
            const cv::Point q0 = a + (b - a) * t / 4, q1 = a + (b - a) * (t + 1) / 4;
            cv::line(img, q0, q1, t % 2 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
          }
        }
        cv::circle(img, p, std::max(1, size / 4), colour, cv::FILLED, cv::LINE_AA);
      }
      break;
    }
    default:
      cv::rectangle(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, colour, cv::FILLED);
      cv::rectangle(img, {p.x - size, p.y - size}, {p.x + size, p.y + size}, cv::Scalar(0, 0, 0), 1);
  }
}

void MapCanvas::draw_frame(const std::string& title, const std::string& subtitle, cv::Scalar title_colour) {
  const cv::Scalar black(0, 0, 0), grey(90, 90, 90);
  // Clear the margins (data may have been drawn beyond the panel).
  const cv::Scalar white(255, 255, 255);
  cv::rectangle(img_, {0, 0}, {img_.cols - 1, panel_.y - 1}, white, cv::FILLED);
  cv::rectangle(img_, {0, 0}, {panel_.x - 1, img_.rows - 1}, white, cv::FILLED);
  cv::rectangle(img_, {0, panel_.y + panel_.height}, {img_.cols - 1, img_.rows - 1}, white, cv::FILLED);
  cv::rectangle(img_, {panel_.x + panel_.width, 0}, {img_.cols - 1, img_.rows - 1}, white, cv::FILLED);
  text(img_, part_label_.empty() ? title : title + " (" + part_label_ + ")", {10, 24}, 0.65, title_colour, 2);
  std::vector<std::string> lines;
  for (std::size_t a = 0; a <= subtitle.size();) {
    const std::size_t b = std::min(subtitle.find('\n', a), subtitle.size());
    for (auto& l : wrap_text(subtitle.substr(a, b - a), img_.cols - 20)) lines.push_back(l);
    a = b + 1;
  }
  for (int k = 0; k < std::min<int>(header_lines_, lines.size()); ++k)
    text(img_, lines[k], {10, 46 + 18 * k}, 0.42, k == 0 ? grey : title_colour, 1);
  cv::rectangle(img_, panel_, black, 1);
  // Axes in metres.
  const double w_m = max_.x() - min_.x(), h_m = max_.y() - min_.y();
  const double step = nice_step(std::max(w_m, h_m), std::max(3, std::max(panel_.width, panel_.height) / 110));
  const int dec = step < 1 ? (step < 0.1 ? 2 : 1) : 0;
  for (double x = std::ceil(min_.x() / step) * step; x <= max_.x() + 1e-9; x += step) {
    const int u = to_pxi(x, 0).x;
    cv::line(img_, {u, panel_.y + panel_.height}, {u, panel_.y + panel_.height + 6}, black, 1);
    const std::string s = fmt(x, dec);
    const auto ts = text_size(s, 0.42);
    text(img_, s, {u - ts.width / 2, panel_.y + panel_.height + 8 + ts.height + 2}, 0.42, black);
  }
  // The y axis' name at mid-height; a tick label that would touch it is left out (its tick stays).
  const cv::Point y_name(8, panel_.y + panel_.height / 2);
  const cv::Size y_name_size = text_size("y [m]", 0.5);
  const cv::Rect y_name_box(y_name.x - 2, y_name.y - y_name_size.height - 3, y_name_size.width + 4,
                            y_name_size.height + 6);
  for (double y = std::ceil(min_.y() / step) * step; y <= max_.y() + 1e-9; y += step) {
    const int v = to_pxi(0, y).y;
    cv::line(img_, {panel_.x - 6, v}, {panel_.x, v}, black, 1);
    const std::string s = fmt(y, dec);
    const auto ts = text_size(s, 0.42);
    const cv::Point org(panel_.x - 9 - ts.width, v + ts.height / 2);
    if ((cv::Rect(org.x, org.y - ts.height, ts.width, ts.height) & y_name_box).area() > 0) continue;
    text(img_, s, org, 0.42, black);
  }
  text(img_, "x [m]", {panel_.x + panel_.width / 2 - 20, panel_.y + panel_.height + 48}, 0.5, black);
  text(img_, "y [m]", y_name, 0.5, black);
  // Scale bar in the bottom margin, left, under the tick labels (never over the map).
  double bar_m = nice_step(w_m / 8.0, 1);
  int bar_px = static_cast<int>(std::lround(bar_m * ppm_));
  if (bar_px > panel_.width / 3) {
    bar_m = nice_step(w_m / 16.0, 1);
    bar_px = static_cast<int>(std::lround(bar_m * ppm_));
  }
  if (bar_px > 4 && bar_px < panel_.width - 20) {
    const std::string label = fmt(bar_m, bar_m < 1 ? 1 : 0) + " m";
    const int lw = text_size(label, 0.42).width;
    const cv::Point o(panel_.x + lw + 8, panel_.y + panel_.height + 50);
    text(img_, label, {panel_.x, o.y + 1}, 0.42, black);
    cv::rectangle(img_, {o.x, o.y - 4}, {o.x + bar_px, o.y}, black, cv::FILLED);
    cv::line(img_, {o.x, o.y - 8}, {o.x, o.y}, black, 1);
    cv::line(img_, {o.x + bar_px, o.y - 8}, {o.x + bar_px, o.y}, black, 1);
  }
  // North arrow (+y of the map frame) in the top-right corner of the header, outside the map.
  const cv::Point n(img_.cols - 22, 6);
  std::vector<cv::Point> arrow = {{n.x, n.y}, {n.x - 7, n.y + 18}, {n.x, n.y + 13}, {n.x + 7, n.y + 18}};
  cv::fillConvexPoly(img_, arrow, black, cv::LINE_AA);
  cv::line(img_, {n.x, n.y + 13}, {n.x, n.y + 24}, black, 2);
  text(img_, "N", {n.x - 24, n.y + 18}, 0.45, black, 1);
}

void MapCanvas::draw_colorbar(const std::string& label, double lo, double hi, int y_top,
                              const std::vector<std::pair<double, std::string>>& marks) {
  const int x0 = panel_.x + panel_.width + 20, w = 22;
  const int h = std::min(260, std::max(120, img_.rows - y_top - 160));
  text(img_, label, {x0, y_top}, 0.45, {0, 0, 0});
  const int top = y_top + 10;
  for (int k = 0; k < h; ++k) {
    const Rgb c = viridis(1.0 - static_cast<double>(k) / (h - 1));
    cv::line(img_, {x0, top + k}, {x0 + w, top + k}, bgr(c), 1);
  }
  cv::rectangle(img_, {x0, top}, {x0 + w, top + h - 1}, {0, 0, 0}, 1);
  const double step = nice_step(hi - lo, 5);
  const int dec = step < 1 ? 1 : 0;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9; v += step) {
    const int y = top + static_cast<int>(std::lround((hi - v) / (hi - lo) * (h - 1)));
    cv::line(img_, {x0 + w, y}, {x0 + w + 5, y}, {0, 0, 0}, 1);
    text(img_, fmt(v, dec), {x0 + w + 8, y + 5}, 0.42, {0, 0, 0});
  }
  // Marked levels (e.g. the -67 / -75 dBm requirements): a line across the bar, the label left of it.
  for (const auto& [v, name] : marks) {
    if (!(v >= lo && v <= hi)) continue;
    const int y = top + static_cast<int>(std::lround((hi - v) / (hi - lo) * (h - 1)));
    cv::line(img_, {x0 - 4, y}, {x0 + w + 4, y}, {255, 255, 255}, 3);
    cv::line(img_, {x0 - 4, y}, {x0 + w + 4, y}, {0, 0, 0}, 1);
    text(img_, name, {x0 + w + 44, y + 5}, 0.4, {0, 0, 0});
  }
}

int MapCanvas::draw_legend(const std::vector<LegendItem>& items, int y_top) {
  const int x0 = panel_.x + panel_.width + 20;
  // A legend longer than the image (a long, flat map) gets room: white rows added at the bottom.
  int need = y_top;
  for (const auto& it : items) {
    const std::size_t n = std::max<std::size_t>(1, wrap_text(it.label, kLegendTextPx).size());
    need += static_cast<int>(17 * (n - 1) + 22);
  }
  if (need + 8 > img_.rows)
    cv::copyMakeBorder(img_, img_, 0, need + 8 - img_.rows, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
  int y = y_top;
  for (const auto& it : items) {
    if (it.shape != ' ') marker(img_, {x0 + 8, y}, it.shape, 6, it.colour);
    const auto lines = wrap_text(it.label, kLegendTextPx);
    for (std::size_t k = 0; k < lines.size(); ++k) {
      text(img_, lines[k], {x0 + 22, y + 5}, 0.42, it.shape == ' ' ? it.colour : cv::Scalar(0, 0, 0));
      y += k + 1 < lines.size() ? 17 : 22;
    }
    if (lines.empty()) y += 22;
  }
  return y;
}

std::vector<std::string> wrap_text(const std::string& s, int max_px, double scale) {
  std::vector<std::string> out;
  std::string line;
  std::size_t a = 0;
  while (a < s.size()) {
    std::size_t b = s.find(' ', a);
    if (b == std::string::npos) b = s.size();
    const std::string word = s.substr(a, b - a);
    const std::string cand = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_size(cand, scale).width > max_px) {
      out.push_back(line);
      line = word;
    } else {
      line = cand;
    }
    a = b + 1;
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

bool LabelPlacer::place(cv::Mat& img, cv::Point anchor, const std::string& s, cv::Scalar colour, double scale,
                        int max_radius_px, bool leader) {
  int base = 0;
  const cv::Size ts = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, std::max(scale, kMinTextScale), 1, &base);
  const int w = ts.width + 4, h = ts.height + base + 4;  // box with a 2 px halo
  // Directions in a fixed order: E, W, N, S, NE, NW, SE, SW.
  static const int dirs[8][2] = {{1, 0}, {-1, 0}, {0, -1}, {0, 1}, {1, -1}, {-1, -1}, {1, 1}, {-1, 1}};
  auto free = [&](const cv::Rect& r) {
    if ((r & bounds_) != r) return false;
    for (const auto& b : blocked_)
      if ((r & b).area() > 0) return false;
    for (const auto& p : placed_)
      if ((r & p.box).area() > 0) return false;
    return true;
  };
  bool first_ring = true;
  for (int rad = 7; rad <= max_radius_px; rad = rad < 20 ? rad + 7 : rad + 12) {
    for (const auto& d : dirs) {
      // The box's side nearest to the anchor sits `rad` px away in direction d.
      const int cx = anchor.x + d[0] * (rad + w / 2), cy = anchor.y + d[1] * (rad + h / 2);
      const cv::Rect r(cx - w / 2, cy - h / 2, w, h);
      if (!free(r)) continue;
      if (!first_ring && leader) {
        const cv::Point end(std::clamp(anchor.x, r.x, r.x + r.width - 1),
                            std::clamp(anchor.y, r.y, r.y + r.height - 1));
        // From just outside the anchor's marker (12 px, the largest marker's radius) to the box.
        const double n = std::hypot(d[0], d[1]);
        const cv::Point start(anchor.x + static_cast<int>(std::lround(12 * d[0] / n)),
                              anchor.y + static_cast<int>(std::lround(12 * d[1] / n)));
        if (std::abs(end.x - anchor.x) + std::abs(end.y - anchor.y) > 14)
          cv::line(img, start, end, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
      }
      const cv::Point org(r.x + 2, r.y + 2 + ts.height);
      text(img, s, org, scale, cv::Scalar(255, 255, 255), 3);
      text(img, s, org, scale, colour, 1);
      placed_.push_back({s, r, anchor});
      return true;
    }
    first_ring = false;
  }
  ++hidden_;
  return false;
}

nlohmann::json LabelPlacer::to_json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : placed_)
    list.push_back({{"text", p.text},
                    {"box_px", {p.box.x, p.box.y, p.box.width, p.box.height}},
                    {"anchor_px", {p.anchor.x, p.anchor.y}}});
  return {{"placed", list}, {"hidden", hidden_}};
}

ViewResult publish(const cv::Mat& bgr_image, nlohmann::json sidecar, const std::string& png_path,
                   const std::string& kind, int text_cap_px) {
  namespace fs = std::filesystem;
  const fs::path p(png_path);
  if (p.extension() != ".png") throw UsageError("output '" + png_path + "': the image must end in .png");
  if (!p.parent_path().empty() && !fs::is_directory(p.parent_path()))
    throw IoError(png_path + ": directory " + p.parent_path().string() + " does not exist");
  ViewResult res;
  res.kind = kind;
  res.png_path = png_path;
  res.sidecar_path = sidecar_path_for(png_path);
  res.width = bgr_image.cols;
  res.height = bgr_image.rows;
  res.min_text_cap_px = text_cap_px;
  sidecar["kind"] = kind;
  sidecar["image"] = {{"file", p.filename().string()},
                      {"width_px", res.width},
                      {"height_px", res.height},
                      {"min_text_cap_px", text_cap_px}};
  res.sidecar_json = sidecar.dump(2) + "\n";
  // The sidecar is published first, the PNG last: a PNG on disk always has its sidecar beside it.
  io::publish_file(png_path, [&](const std::string& tmp) {
    if (bgr_image.type() != CV_8UC3 && bgr_image.type() != CV_8UC4)
      throw UsageError(png_path + ": the view's image is not 8-bit BGR(A)");
    io::write_file(tmp, detail::encode_png(bgr_image.data, bgr_image.cols, bgr_image.rows, bgr_image.channels(),
                                           bgr_image.step, /*bgr=*/true, 6));
    io::write_file_atomic(res.sidecar_path, res.sidecar_json);
  });
  return res;
}

nlohmann::json to_json(const InterpolationConfig& c) {
  nlohmann::json j;
  j["method"] = to_string(c.method);
  j["max_distance_m"] = c.max_distance_m;
  j["distance"] = "geodesic over free space (16-connected Dijkstra, no corner cutting)";
  j["missing_rssi_dbm"] = c.missing_rssi_dbm;
  j["snap_m"] = c.snap_m;
  if (c.method == InterpolationMethod::Idw) {
    j["idw_power"] = c.idw_power;
    j["idw_min_distance_m"] = c.idw_min_distance_m;
  } else {
    j["kernel"] = "squared exponential x Wendland C2 taper (support max_distance_m), on geodesic distance";
    j["mean"] = "constant = missing_rssi_dbm";
    j["gp_length_scale_m"] = c.gp_length_scale_m;
    j["gp_signal_sigma_db"] = c.gp_signal_sigma_db;
    j["gp_noise_sigma_db"] = c.gp_noise_sigma_db;
  }
  return j;
}

nlohmann::json to_json(const GridGeometry& g) {
  return {{"origin_m", {g.origin_x, g.origin_y}},
          {"resolution_m", g.resolution},
          {"size_cells", {g.width, g.height}},
          {"extent_m", {{g.origin_x, g.origin_y}, {g.max_x(), g.max_y()}}}};
}

}  // namespace radiomap::render::detail

namespace radiomap::render {
std::string sidecar_path_for(const std::string& png_path) {
  std::filesystem::path p(png_path);
  p.replace_extension(".json");
  return p.string();
}
}  // namespace radiomap::render
