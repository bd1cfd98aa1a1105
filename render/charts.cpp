// Charts of an evaluation (recall@N, per-rank error) and the Wi-Fi correlation matrix, drawn with OpenCV.
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "radiomap/error.hpp"
#include "radiomap/render/views.hpp"
#include "view_docs.hpp"

namespace radiomap::render {
namespace {

using nlohmann::json;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255);

// An x-y plot area with linear axes, ticks, grid and labels.
class Chart {
 public:
  static constexpr int W = 960, H = 600, L = 90, R = 40, T = 70, B = 70;
  Chart(double x0, double x1, double y0, double y1) : x0_(x0), x1_(x1), y0_(y0), y1_(y1) {
    img_ = cv::Mat(H, W, CV_8UC3, kWhite);
  }
  cv::Point px(double x, double y) const {
    return {static_cast<int>(std::lround(L + (x - x0_) / (x1_ - x0_) * (W - L - R))),
            static_cast<int>(std::lround(H - B - (y - y0_) / (y1_ - y0_) * (H - T - B)))};
  }
  void axes(const std::string& title, const std::string& subtitle, const std::string& xlabel, const std::string& ylabel,
            double xstep, double ystep) {
    for (double y = std::ceil(y0_ / ystep) * ystep; y <= y1_ + 1e-9; y += ystep) {
      cv::line(img_, px(x0_, y), px(x1_, y), kGrid, 1);
      const std::string s = detail::fmt(y, ystep < 1 ? 1 : 0);
      const auto ts = detail::text_size(s, 0.45);
      detail::text(img_, s, {L - 10 - ts.width, px(x0_, y).y + 5}, 0.45, kBlack);
    }
    for (double x = std::ceil(x0_ / xstep) * xstep; x <= x1_ + 1e-9; x += xstep) {
      cv::line(img_, px(x, y0_), px(x, y0_) + cv::Point(0, 6), kBlack, 1);
      const std::string s = detail::fmt(x, xstep < 1 ? 1 : 0);
      const auto ts = detail::text_size(s, 0.45);
      detail::text(img_, s, {px(x, y0_).x - ts.width / 2, H - B + 24}, 0.45, kBlack);
    }
    cv::rectangle(img_, px(x0_, y1_), px(x1_, y0_), kBlack, 1);
    detail::text(img_, title, {20, 30}, 0.7, kBlack, 2);
    if (!subtitle.empty()) detail::text(img_, subtitle, {20, 54}, 0.45, cv::Scalar(90, 90, 90));
    const auto xs = detail::text_size(xlabel, 0.55);
    detail::text(img_, xlabel, {L + (W - L - R - xs.width) / 2, H - 20}, 0.55, kBlack);
    // Vertical y label: draw horizontally on a small image and rotate.
    const auto ys = detail::text_size(ylabel, 0.55);
    cv::Mat lab(ys.height + 10, ys.width + 4, CV_8UC3, kWhite);
    detail::text(lab, ylabel, {2, ys.height + 3}, 0.55, kBlack);
    cv::Mat rot;
    cv::rotate(lab, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y_at = std::max(0, T + (H - T - B - rot.rows) / 2);
    if (y_at + rot.rows <= H) rot.copyTo(img_(cv::Rect(8, y_at, rot.cols, rot.rows)));
  }
  struct Item {
    std::string first;
    cv::Scalar second;
    char shape;
  };
  void legend(const std::vector<Item>& items, bool top_right) {
    int w = 0;
    for (const auto& it : items) w = std::max(w, detail::text_size(it.first, 0.5).width);
    const int x = top_right ? W - R - w - 50 : L + 12, y0 = top_right ? T + 12 : H - B - 12 - 24 * int(items.size());
    cv::rectangle(img_, {x - 8, y0 - 4}, {x + w + 40, y0 + 24 * int(items.size()) + 2}, kWhite, cv::FILLED);
    cv::rectangle(img_, {x - 8, y0 - 4}, {x + w + 40, y0 + 24 * int(items.size()) + 2}, cv::Scalar(160, 160, 160), 1);
    for (std::size_t k = 0; k < items.size(); ++k) {
      const int y = y0 + 12 + 24 * static_cast<int>(k);
      cv::line(img_, {x, y}, {x + 22, y}, items[k].second, 2, cv::LINE_AA);
      detail::marker(img_, {x + 11, y}, items[k].shape, 4, items[k].second);
      detail::text(img_, items[k].first, {x + 30, y + 5}, 0.5, kBlack);
    }
  }
  cv::Mat& image() { return img_; }

 private:
  double x0_, x1_, y0_, y1_;
  cv::Mat img_;
};

const char* mode_label(const std::string& m) {
  if (m == "lidar") return "LiDAR-based";
  if (m == "wifi") return "Wi-Fi-based";
  if (m == "fused") return "LiDAR + Wi-Fi";
  return "?";
}
cv::Scalar mode_colour(const std::string& m) {
  if (m == "lidar") return detail::bgr(detail::category(0));
  if (m == "wifi") return detail::bgr(detail::category(1));
  return detail::bgr(detail::category(2));
}
char mode_shape(const std::string& m) { return m == "lidar" ? 's' : (m == "wifi" ? '^' : 'o'); }

EvalDoc load_eval(const std::string& eval_json, std::string& source) {
  const std::string text = json_argument_text(eval_json, &source);
  return eval_doc(eval::read_eval_json(text, source), source);
}

}  // namespace

ViewResult render_channel_chart(const SiteData& site, const std::string& png_path) {
  // Each AP once, on the first non-zero channel it was heard on.
  std::map<Mac, int> channel_of;
  for (const auto& f : site.fingerprints)
    for (const auto& r : f.readings) {
      int& ch = channel_of[r.mac];
      if (ch == 0) ch = r.channel;
    }
  if (channel_of.empty()) throw UsageError("channel chart: the fingerprints hear no AP");
  std::map<int, int> g24, g5;
  int unknown = 0;
  for (const auto& [mac, ch] : channel_of) {
    if (ch >= 1 && ch <= 14)
      ++g24[ch];
    else if (ch > 14)
      ++g5[ch];
    else
      ++unknown;
  }
  int peak = 1;
  for (const auto& m : {g24, g5})
    for (const auto& [ch, n] : m) peak = std::max(peak, n);
  const double ymax = std::max(2.0, std::ceil(peak * 1.25));
  const double ystep = ymax <= 10 ? 1 : (ymax <= 25 ? 5 : 10);
  const std::string title = (site.name.empty() ? std::string("site") : site.name) + ": Wi-Fi channel usage";
  // Channel 0: a transmitter without a Wi-Fi channel (a Bluetooth LE advertiser, or a log without channels).
  const std::string sub =
      unknown ? std::to_string(channel_of.size() - static_cast<std::size_t>(unknown)) + " Wi-Fi APs" +
                    (g5.empty() ? ", none on 5 GHz" : "") + "; " + std::to_string(unknown) +
                    " on channel 0 (Bluetooth LE or unknown), not drawn; shading: 22 MHz spans"
              : std::to_string(channel_of.size()) + " APs heard" + (g5.empty() ? ", none on 5 GHz" : "") +
                    "; shading: each AP's 22 MHz span (channels within 4 overlap)";
  // 2.4 GHz: each AP's 22 MHz span (its channel +-2, channels 5 MHz apart) shaded, then the bars.
  Chart a(0, 15, 0, ymax);
  a.axes(title + ", 2.4 GHz", sub, "channel", "APs", 1, ystep);
  const cv::Scalar bar = detail::bgr(0, 114, 178), span = detail::bgr(86, 180, 233);
  for (const auto& [ch, n] : g24) {
    cv::Mat layer = a.image().clone();
    cv::rectangle(layer, a.px(std::max(0.0, ch - 2.2), 0), a.px(std::min(15.0, ch + 2.2), n), span, cv::FILLED);
    cv::addWeighted(layer, 0.25, a.image(), 0.75, 0, a.image());
  }
  for (const auto& [ch, n] : g24) {
    cv::rectangle(a.image(), a.px(ch - 0.3, 0), a.px(ch + 0.3, n), bar, cv::FILLED);
    const std::string s = std::to_string(n);
    const auto ts = detail::text_size(s, 0.5);
    detail::text(a.image(), s, {a.px(ch, n).x - ts.width / 2, a.px(ch, n).y - 6}, 0.5, kBlack);
  }
  // 5 GHz: the channels in use, one slot each.
  const int slots = std::max<int>(1, static_cast<int>(g5.size()));
  Chart b(0.4, slots + 0.6, 0, ymax);
  b.axes(title + ", 5 GHz", g5.empty() ? "no AP heard on 5 GHz" : "one slot per channel in use (channel number below)",
         "channel", "APs", 1000, ystep);  // no numeric x ticks: the slots are labelled with their channel
  int k = 1;
  for (const auto& [ch, n] : g5) {
    cv::rectangle(b.image(), b.px(k - 0.3, 0), b.px(k + 0.3, n), bar, cv::FILLED);
    const std::string s = std::to_string(n), c = std::to_string(ch);
    auto ts = detail::text_size(s, 0.5);
    detail::text(b.image(), s, {b.px(k, n).x - ts.width / 2, b.px(k, n).y - 6}, 0.5, kBlack);
    ts = detail::text_size(c, 0.45);
    detail::text(b.image(), c, {b.px(k, 0).x - ts.width / 2, Chart::H - Chart::B + 24}, 0.45, kBlack);
    ++k;
  }
  cv::Mat img;
  if (g5.empty())
    img = a.image();  // no 5 GHz panel without a 5 GHz AP (the subtitle says so)
  else
    cv::vconcat(a.image(), b.image(), img);
  json side;
  side["site"] = site.name;
  side["drawn"] = {"APs per 2.4 GHz channel, with each AP's 22 MHz span", "APs per 5 GHz channel in use"};
  json j24 = json::object(), j5 = json::object();
  for (const auto& [ch, n] : g24) j24[std::to_string(ch)] = n;
  for (const auto& [ch, n] : g5) j5[std::to_string(ch)] = n;
  side["aps"] = channel_of.size();
  side["aps_per_channel"] = {{"2.4 GHz", j24}, {"5 GHz", j5}};
  side["unknown_channel"] = unknown;
  return detail::publish(img, side, png_path, "channels");
}

ViewResult render_recall_chart(const std::string& eval_json, const std::string& png_path) {
  std::string source;
  const EvalDoc e = load_eval(eval_json, source);
  std::size_t n = 0;
  bool percent = false;
  for (const auto& [name, m] : e.modes) {
    n = std::max(n, m.recall_at.size());
    for (double v : m.recall_at) percent |= v > 1.0 + 1e-9;
  }
  if (n == 0) throw InputError(source, 0, "modes.*.recall_at", "no recall values to draw");
  const double scale = percent ? 1.0 : 100.0;
  Chart c(1, std::max<double>(2, n), 0, 100);
  c.axes("Recall at N candidates", "candidate correct within 3 m of the ground truth; " + source,
         "N (number of candidates)", "recall [%]", n > 12 ? 2 : 1, 10);
  std::vector<Chart::Item> leg;
  json modes = json::object();
  for (const auto& [name, m] : e.modes) {
    if (m.recall_at.empty()) continue;
    std::vector<cv::Point> pts;
    json vals = json::array();
    for (std::size_t k = 0; k < m.recall_at.size(); ++k) {
      pts.push_back(c.px(double(k + 1), m.recall_at[k] * scale));
      vals.push_back(m.recall_at[k] * scale);
    }
    cv::polylines(c.image(), std::vector<std::vector<cv::Point>>{pts}, false, mode_colour(name), 2, cv::LINE_AA);
    for (const auto& p : pts) detail::marker(c.image(), p, mode_shape(name), 4, mode_colour(name));
    leg.push_back({std::string(mode_label(name)) + "  (R@1 " + detail::fmt(m.recall_at[0] * scale, 1) + " %)",
                   mode_colour(name), mode_shape(name)});
    modes[name] = vals;
  }
  c.legend(leg, false);
  json side;
  side["source"] = source;
  side["drawn"] = {"recall@N curves per mode"};
  side["recall_percent"] = modes;
  side["axes"] = {{"x", "N"}, {"y", "recall [%]"}, {"y_range", {0, 100}}};
  side["colour_scale"] = {
      {"type", "categorical"}, {"lidar", "tab:blue"}, {"wifi", "tab:orange"}, {"fused", "tab:green"}};
  return detail::publish(c.image(), side, png_path, "recall");
}

ViewResult render_error_chart(const std::string& eval_json, const std::string& png_path) {
  std::string source;
  const EvalDoc e = load_eval(eval_json, source);
  int max_rank = 0;
  double ymax = 0;
  for (const auto& [name, m] : e.modes)
    for (const auto& r : m.rank_error) {
      max_rank = std::max(max_rank, r.rank);
      ymax = std::max({ymax, r.max, r.mean + r.std});
    }
  if (max_rank == 0) throw InputError(source, 0, "modes.*.rank_error", "no per-rank errors to draw");
  ymax = std::max(1.0, ymax * 1.08);
  const double ystep = detail::nice_step(ymax, 8);
  ymax = std::ceil(ymax / ystep) * ystep;
  Chart c(0.5, max_rank + 0.5, 0, ymax);
  c.axes("Distance to ground truth per candidate rank", "mean (line), min..max (bar); " + source, "candidate rank",
         "error [m]", max_rank > 12 ? 2 : 1, ystep);
  std::vector<Chart::Item> leg;
  json modes = json::object();
  const int nm = static_cast<int>(e.modes.size());
  for (int mi = 0; mi < nm; ++mi) {
    const auto& [name, m] = e.modes[mi];
    if (m.rank_error.empty()) continue;
    const double off = (mi - (nm - 1) / 2.0) * 0.18;
    std::vector<cv::Point> pts;
    json vals = json::array();
    for (const auto& r : m.rank_error) {
      const double x = r.rank + off;
      cv::line(c.image(), c.px(x, r.min), c.px(x, r.max), mode_colour(name), 1, cv::LINE_AA);
      cv::line(c.image(), c.px(x - 0.06, r.min), c.px(x + 0.06, r.min), mode_colour(name), 1);
      cv::line(c.image(), c.px(x - 0.06, r.max), c.px(x + 0.06, r.max), mode_colour(name), 1);
      pts.push_back(c.px(x, r.mean));
      vals.push_back({{"rank", r.rank}, {"mean", r.mean}, {"std", r.std}, {"min", r.min}, {"max", r.max}});
    }
    cv::polylines(c.image(), std::vector<std::vector<cv::Point>>{pts}, false, mode_colour(name), 2, cv::LINE_AA);
    for (const auto& p : pts) detail::marker(c.image(), p, mode_shape(name), 4, mode_colour(name));
    leg.push_back({std::string(mode_label(name)) + "  (top-1 mean " + detail::fmt(m.rank_error[0].mean, 1) + " m)",
                   mode_colour(name), mode_shape(name)});
    modes[name] = vals;
  }
  c.legend(leg, true);
  json side;
  side["source"] = source;
  side["drawn"] = {"per-rank mean error with min/max bars per mode"};
  side["rank_error_m"] = modes;
  side["axes"] = {{"x", "rank"}, {"y", "error [m]"}, {"y_range", {0, ymax}}};
  side["colour_scale"] = {
      {"type", "categorical"}, {"lidar", "tab:blue"}, {"wifi", "tab:orange"}, {"fused", "tab:green"}};
  return detail::publish(c.image(), side, png_path, "errors");
}

namespace {
std::vector<ApReading> strongest(const std::vector<ApReading>& r, std::size_t n) {
  std::vector<ApReading> s = r;
  std::stable_sort(s.begin(), s.end(), [](const ApReading& a, const ApReading& b) {
    return a.rssi_dbm != b.rssi_dbm ? a.rssi_dbm > b.rssi_dbm : a.mac < b.mac;
  });
  if (s.size() > n) s.resize(n);
  return s;
}
}  // namespace

namespace {
// C_ij = log2(-S_t,i - S_k,j) where A_t,i = A_k,j, else 0 (paper, section B).
std::vector<std::vector<double>> correlation(const std::vector<ApReading>& q, const std::vector<ApReading>& k) {
  std::vector<std::vector<double>> C(q.size(), std::vector<double>(k.size(), 0.0));
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t j = 0; j < k.size(); ++j)
      if (q[i].mac == k[j].mac) {
        const double arg = -static_cast<double>(q[i].rssi_dbm) - k[j].rssi_dbm;
        C[i][j] = arg > 0 ? std::log2(arg) : 0.0;
      }
  return C;
}
}  // namespace

double correlation_score(const WifiScan& query, const Fingerprint& fingerprint, std::size_t max_aps) {
  double h = 0;
  for (const auto& row : correlation(strongest(query.readings, max_aps), strongest(fingerprint.readings, max_aps)))
    for (double v : row) h += v;
  return h;
}

std::size_t best_correlated_fingerprint(const WifiScan& query, const std::vector<Fingerprint>& fingerprints,
                                        std::size_t max_aps) {
  if (fingerprints.empty()) throw UsageError("correlation: there is no fingerprint");
  std::size_t best = 0;
  double best_h = -1;
  for (std::size_t k = 0; k < fingerprints.size(); ++k) {
    const double h = correlation_score(query, fingerprints[k], max_aps);
    if (h > best_h) {
      best_h = h;
      best = k;
    }
  }
  return best;
}

ViewResult render_correlation_matrix(const WifiScan& query, const Fingerprint& fp, const CorrelationOptions& o,
                                     const std::string& png_path) {
  const auto q = strongest(query.readings, o.max_aps), k = strongest(fp.readings, o.max_aps);
  if (q.empty() || k.empty()) throw UsageError("correlation: the query scan and the fingerprint must hear an AP");
  const auto C = correlation(q, k);
  double H = 0, cmax = 0;
  int shared = 0;
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t j = 0; j < k.size(); ++j)
      if (q[i].mac == k[j].mac) {
        H += C[i][j];
        cmax = std::max(cmax, C[i][j]);
        ++shared;
      }
  const int cell = std::clamp(560 / static_cast<int>(std::max(q.size(), k.size())), 14, 40);
  const int left = 230, top = 90, right = 170, bottom = 230;
  const int W = left + cell * static_cast<int>(k.size()) + right, Hh = top + cell * static_cast<int>(q.size()) + bottom;
  cv::Mat img(std::max(Hh, 440), std::max(W, 900), CV_8UC3, kWhite);
  const double hi = std::max(1.0, std::ceil(cmax));
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t j = 0; j < k.size(); ++j) {
      const cv::Rect r(left + int(j) * cell, top + int(i) * cell, cell, cell);
      const cv::Scalar col = C[i][j] > 0 ? detail::bgr(viridis(C[i][j] / hi)) : cv::Scalar(245, 245, 245);
      cv::rectangle(img, r, col, cv::FILLED);
      cv::rectangle(img, r, cv::Scalar(200, 200, 200), 1);
      if (C[i][j] > 0 && cell >= 28)
        detail::text(img, detail::fmt(C[i][j], 1), {r.x + 3, r.y + cell / 2 + 4}, 0.35,
                     C[i][j] / hi > 0.6 ? kBlack : kWhite);
    }
  for (std::size_t i = 0; i < q.size(); ++i) {
    const std::string s = format_mac(q[i].mac) + " " + std::to_string(q[i].rssi_dbm);
    detail::text(img, s, {8, top + int(i) * cell + cell / 2 + 4}, 0.38, kBlack);
  }
  for (std::size_t j = 0; j < k.size(); ++j) {
    const std::string s = format_mac(k[j].mac) + " " + std::to_string(k[j].rssi_dbm);
    const auto ts = detail::text_size(s, 0.38);
    cv::Mat lab(ts.height + 8, ts.width + 4, CV_8UC3, kWhite);
    detail::text(lab, s, {2, ts.height + 2}, 0.38, kBlack);
    cv::Mat rot;
    cv::rotate(lab, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = left + int(j) * cell + (cell - rot.cols) / 2, y = top + int(q.size()) * cell + 6;
    if (x >= 0 && y + rot.rows <= img.rows && x + rot.cols <= img.cols)
      rot.copyTo(img(cv::Rect(x, y, rot.cols, rot.rows)));
  }
  const std::string title = o.title.empty() ? "Wi-Fi correlation C_ij = log2(-S_t,i - S_k,j)" : o.title;
  detail::text(img, title, {12, 28}, 0.65, kBlack, 2);
  detail::text(img,
               "rows: query APs (MAC, dBm), columns: fingerprint APs; " + std::to_string(shared) +
                   " shared MACs, H = sum C_ij = " + detail::fmt(H, 2),
               {12, 50}, 0.42, cv::Scalar(90, 90, 90));
  detail::text(img,
               "fingerprint at (" + detail::fmt(fp.position_map.x(), 1) + ", " + detail::fmt(fp.position_map.y(), 1) +
                   ") m; cells: 0 where the MACs differ",
               {12, 68}, 0.42, cv::Scalar(90, 90, 90));
  detail::text(img, "query scan AP (rows)", {8, top - 10}, 0.42, kBlack);
  // Colour bar.
  const int bx = left + cell * int(k.size()) + 30, bh = 200;
  detail::text(img, "C_ij [log2 dB]", {bx - 10, top - 10}, 0.42, kBlack);
  for (int y = 0; y < bh; ++y)
    cv::line(img, {bx, top + y}, {bx + 20, top + y}, detail::bgr(viridis(1.0 - double(y) / (bh - 1))), 1);
  cv::rectangle(img, {bx, top}, {bx + 20, top + bh - 1}, kBlack, 1);
  for (double v = 0; v <= hi + 1e-9; v += detail::nice_step(hi, 5)) {
    const int y = top + static_cast<int>(std::lround((hi - v) / hi * (bh - 1)));
    detail::text(img, detail::fmt(v, 1), {bx + 26, y + 5}, 0.4, kBlack);
  }
  cv::rectangle(img, {bx, top + bh + 14}, {bx + 20, top + bh + 30}, cv::Scalar(245, 245, 245), cv::FILLED);
  cv::rectangle(img, {bx, top + bh + 14}, {bx + 20, top + bh + 30}, cv::Scalar(200, 200, 200), 1);
  detail::text(img, "0: MAC differs", {bx + 26, top + bh + 27}, 0.4, kBlack);

  json side;
  side["drawn"] = {"correlation matrix of a query scan against a fingerprint"};
  side["formula"] = "C_ij = log2(-S_t,i - S_k,j) if MAC_t,i == MAC_k,j else 0; H = sum_ij C_ij";
  json rows = json::array(), cols = json::array(), mat = json::array();
  for (const auto& r : q) rows.push_back({{"mac", format_mac(r.mac)}, {"rssi_dbm", r.rssi_dbm}});
  for (const auto& r : k) cols.push_back({{"mac", format_mac(r.mac)}, {"rssi_dbm", r.rssi_dbm}});
  for (const auto& row : C) mat.push_back(row);
  side["rows_query"] = rows;
  side["columns_fingerprint"] = cols;
  side["matrix"] = mat;
  side["H"] = H;
  side["shared_macs"] = shared;
  side["max_aps"] = o.max_aps;
  side["fingerprint_position_m"] = {fp.position_map.x(), fp.position_map.y(), fp.position_map.z()};
  side["colour_scale"] = {{"type", "viridis"}, {"min", 0}, {"max", hi}, {"unit", "log2(dB)"}};
  return detail::publish(img, side, png_path, "correlation");
}

}  // namespace radiomap::render
