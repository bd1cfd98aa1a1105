// The fast projection and extraction (issue 12) against plain references on real-size scans: the range image and
// the descriptors written out with straightforward double math (std::atan2, std::log1p, the DFT's sums), and the
// previous implementation's exact output (tests/engine/data/fourier_previous.txt).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "radiomap/angles.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/reloc/extractors.hpp"
#include "real_size_scans.hpp"

namespace radiomap {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// Reference projection: the convention of reloc/extractors.hpp, in double. A point whose column or row changes when
// its azimuth or elevation moves by 2e-4 deg, or whose range is within 1e-5 (relative) of a limit, is "on an edge":
// the fast path may put it on either side (its atan2 is good to 1e-6 rad = 5.7e-5 deg, and the float arithmetic of
// (180 - azimuth) * columns / 360 adds up to 1.1e-5 deg), so the pixels it can reach are not compared.
struct ReferenceImage {
  RangeImage image;
  std::vector<bool> on_edge;  // per pixel
  int edge_points = 0;
};

ReferenceImage reference_projection(const LidarScan& scan, const LidarModel& m) {
  ReferenceImage ref;
  ref.image.rows = m.rings;
  ref.image.cols = m.azimuth_bins;
  ref.image.range.assign(static_cast<std::size_t>(m.rings) * m.azimuth_bins, RangeImage::kEmpty);
  ref.on_edge.assign(ref.image.range.size(), false);
  const bool use_ring = scan.ring.size() == scan.points.size() && !scan.points.empty();
  auto row_of = [&](std::size_t i, double el_deg) {
    int ring;
    if (use_ring)
      ring = scan.ring[i] < m.rings ? scan.ring[i] : -1;
    else
      ring = m.ring_of_elevation(el_deg);
    return ring < 0 ? -1 : m.rings - 1 - ring;
  };
  auto col_of = [&](double az_deg) {
    const int c = static_cast<int>(std::floor((180.0 - az_deg) * m.azimuth_bins / 360.0));
    return std::clamp(c, 0, m.azimuth_bins - 1);
  };
  constexpr double kEdgeDeg = 2e-4;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const double x = scan.points[i].x(), y = scan.points[i].y(), z = scan.points[i].z();
    const double r = std::sqrt(x * x + y * y + z * z);
    if (!(r >= m.min_range_m * (1 - 1e-5) && r <= m.max_range_m * (1 + 1e-5))) continue;
    const bool range_edge = !(r >= m.min_range_m * (1 + 1e-5) && r <= m.max_range_m * (1 - 1e-5));
    const double az = std::atan2(y, x) * 180.0 / kPi, el = std::atan2(z, std::hypot(x, y)) * 180.0 / kPi;
    const int row = row_of(i, el), col = col_of(az);
    const int rows[2] = {row_of(i, el - kEdgeDeg), row_of(i, el + kEdgeDeg)};
    const int cols[2] = {col_of(az - kEdgeDeg), col_of(az + kEdgeDeg)};
    if (range_edge || rows[0] != row || rows[1] != row || cols[0] != col || cols[1] != col) {
      ++ref.edge_points;
      for (int rr : {row, rows[0], rows[1]})
        for (int cc : {col, cols[0], cols[1]})
          if (rr >= 0) ref.on_edge[static_cast<std::size_t>(rr) * m.azimuth_bins + cc] = true;
      continue;
    }
    if (row < 0) continue;
    float& px = ref.image.range[static_cast<std::size_t>(row) * m.azimuth_bins + col];
    if (px < 0.0f || r < px) px = static_cast<float>(r);
  }
  return ref;
}

// Reference "fourier" (the contract of reloc/extractors.hpp) and the shared w, in double.
std::vector<double> reference_w(const RangeImage& img) {
  std::vector<double> sum(64, 0.0), w(64, 0.0);
  std::vector<int> n(64, 0);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      if (img.empty_at(r, c)) continue;
      const double az = 180.0 - 360.0 * (c + 0.5) / img.cols;  // centre of column c, increasing-azimuth bins
      const int j = static_cast<int>(std::floor((az + 180.0) / 360.0 * 64)) % 64;
      sum[static_cast<std::size_t>(j)] += std::log1p(static_cast<double>(img.at(r, c)));
      ++n[static_cast<std::size_t>(j)];
    }
  double norm = 0.0;
  for (int j = 0; j < 64; ++j) {
    w[j] = n[j] ? sum[j] / n[j] : 0.0;
    norm += w[j] * w[j];
  }
  for (double& v : w) v = norm > 0 ? v / std::sqrt(norm) : 0.0;
  return w;
}

std::vector<double> reference_fourier_q(const RangeImage& img, const reloc::FourierConfig& cfg) {
  int bands = cfg.bands;
  while (bands > img.rows) bands /= 2;
  const int F = 64 / bands, S = cfg.sectors;
  std::vector<double> cell(static_cast<std::size_t>(bands) * S, 0.0);
  std::vector<int> n(cell.size(), 0);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      if (img.empty_at(r, c)) continue;
      const std::size_t k = static_cast<std::size_t>(r * bands / img.rows) * S + c * S / img.cols;
      const double v = cfg.log_range ? std::log1p(static_cast<double>(img.at(r, c))) : img.at(r, c);
      cell[k] = cfg.max_pool ? std::max(cell[k], v) : cell[k] + v;
      ++n[k];
    }
  if (!cfg.max_pool)
    for (std::size_t k = 0; k < cell.size(); ++k) cell[k] = n[k] ? cell[k] / n[k] : 0.0;
  std::vector<double> q(64, 0.0);
  double norm = 0.0;
  for (int b = 0; b < bands; ++b)
    for (int k = 0; k < F; ++k) {
      std::complex<double> X = 0.0;
      for (int s = 0; s < S; ++s)
        X += cell[static_cast<std::size_t>(b * S + s)] * std::polar(1.0, -2 * kPi * k * s / S);
      q[static_cast<std::size_t>(b * F + k)] = std::pow(std::abs(X) / S, cfg.magnitude_power);
      norm += q[static_cast<std::size_t>(b * F + k)] * q[static_cast<std::size_t>(b * F + k)];
    }
  for (double& v : q) v = norm > 0 ? v / std::sqrt(norm) : 0.0;
  return q;
}

double max_abs_diff(const DescriptorVector& got, const std::vector<double>& want) {
  double e = 0.0;
  for (int i = 0; i < 64; ++i) e = std::max(e, std::abs(got[i] - want[static_cast<std::size_t>(i)]));
  return e;
}

struct ScanCase {
  const char* model;
  double x, y, yaw;
  unsigned seed;
  bool rings;
};
// 16 rings x 1800 columns, 32 x 1024 (with and without rings), an elevation table, a planar scanner.
const ScanCase kCases[] = {{"os1-32", 1.0, 0.5, 0.3, 1, true},        {"os1-32", -6.5, 6.0, -2.0, 2, true},
                           {"os1-32", 9.0, -3.0, 1.2, 3, false},      {"vlp16-hires", 1.0, 0.5, 0.3, 4, true},
                           {"vlp16-hires", -9.0, -2.0, 2.5, 5, true}, {"hdl64e", 4.0, 5.0, -0.7, 6, false}};

LidarScan scan_of(const ScanCase& c) {
  return test::real_size_scan(LidarModel::by_name(c.model), c.x, c.y, c.yaw, c.seed, c.rings);
}

// The fast projection equals the reference pixel for pixel (the nearest return, to float rounding) away from the
// points on an edge; also with 1-3 points cut off the end (the 4-point blocks' tail).
TEST(FastPath, ProjectionMatchesAPlainReference) {
  std::vector<std::pair<LidarModel, LidarScan>> inputs;
  for (const ScanCase& c : kCases) inputs.emplace_back(LidarModel::by_name(c.model), scan_of(c));
  const LidarModel planar = LidarModel::planar(360, 360, 80);
  inputs.emplace_back(planar, test::real_size_scan(planar, 2.0, 1.0, 0.4, 7, false));
  for (auto& [model, scan] : inputs) {
    for (int cut = 0; cut < 4; ++cut) {
      LidarScan s = scan;
      s.points.resize(s.points.size() - static_cast<std::size_t>(cut));
      if (!s.ring.empty()) s.ring.resize(s.points.size());
      const RangeImage got = reloc::project_to_range_image(s, model);
      const ReferenceImage ref = reference_projection(s, model);
      ASSERT_EQ(got.rows, model.rings);
      ASSERT_EQ(got.cols, model.azimuth_bins);
      EXPECT_LT(ref.edge_points, static_cast<int>(s.points.size() / 100)) << model.name;  // the check sees 99 %
      int compared = 0, mismatched = 0;
      for (std::size_t p = 0; p < got.range.size(); ++p) {
        if (ref.on_edge[p]) continue;
        const float a = got.range[p], b = ref.image.range[p];
        const bool same = (a < 0.0f && b < 0.0f) || (a >= 0.0f && b >= 0.0f && std::abs(a - b) <= 1e-6f * b);
        mismatched += !same;
        compared += b >= 0.0f;
        if (!same && mismatched < 5) ADD_FAILURE() << model.name << " pixel " << p << ": " << a << " vs " << b;
      }
      EXPECT_EQ(mismatched, 0) << model.name << " cut " << cut;
      EXPECT_GT(compared, model.rings == 1 ? 300 : 10000) << model.name;
    }
  }
}

// q and w of "fourier" (default and the other pooling paths) and "histogram" from the fast extraction against
// the reference on the same range image. Tolerances (unit vectors; measured at most 1.2e-7 and 1.8e-8 on these
// scans): q 5e-7 (float DFT sums over the sectors), w 5e-8 (the fast w is the exact mean rounded to float, then
// normalised in float; the previous per-pixel float log1p and float sums were 1.8e-7 off).
TEST(FastPath, DescriptorsMatchAPlainReference) {
  reloc::FourierConfig mean_log;
  mean_log.max_pool = false;
  mean_log.log_range = true;
  mean_log.magnitude_power = 0.5;
  reloc::FourierConfig fine;
  fine.bands = 32;
  reloc::FourierConfig one_band;
  one_band.bands = 1;
  for (const ScanCase& c : kCases) {
    const LidarModel model = LidarModel::by_name(c.model);
    const RangeImage img = reloc::project_to_range_image(scan_of(c), model);
    const std::vector<double> w_ref = reference_w(img);
    for (const reloc::FourierConfig& cfg : {reloc::FourierConfig{}, mean_log, fine, one_band}) {
      const Descriptor d = reloc::make_fourier_extractor(model, cfg)->extract(img);
      EXPECT_LT(max_abs_diff(d.q, reference_fourier_q(img, cfg)), 5e-7) << c.model << " bands " << cfg.bands;
      EXPECT_LT(max_abs_diff(d.w, w_ref), 5e-8) << c.model;
    }
    const Descriptor h = make_extractor("histogram", model)->extract(img);
    std::vector<double> hist(64, 0.0);
    double norm = 0.0;
    for (const float v : img.range)
      if (v >= 0.0f) hist[static_cast<std::size_t>(std::min(63, static_cast<int>(v / model.max_range_m * 64)))] += 1;
    for (const double v : hist) norm += v * v;
    for (double& v : hist) v /= std::sqrt(norm);
    EXPECT_LT(max_abs_diff(h.q, hist), 1e-6) << c.model;
    EXPECT_LT(max_abs_diff(h.w, w_ref), 5e-8) << c.model;
  }
}

// The previous implementation's descriptors of the same scans (written by radiomap 74ee064, before the fast path):
// q bit for bit; w (now the exact mean of the logs, where it summed float log1p in float) within 5e-7 (measured
// 1.8e-7).
TEST(FastPath, ReproducesThePreviousImplementation) {
  std::ifstream in(std::string(RADIOMAP_SOURCE_DIR) + "/tests/engine/data/fourier_previous.txt");
  ASSERT_TRUE(in) << "tests/engine/data/fourier_previous.txt";
  std::string line;
  int cases = 0;
  double w_err = 0.0;
  while (std::getline(in, line)) {
    if (line.rfind("case ", 0) != 0) continue;
    std::istringstream head(line.substr(5));
    ScanCase c{};
    std::string model, extractor, params;
    int rings = 0;
    head >> model >> c.x >> c.y >> c.yaw >> c.seed >> rings >> extractor >> params;
    c.model = model.c_str();
    c.rings = rings != 0;
    DescriptorVector q, w;
    for (DescriptorVector* v : {&q, &w}) {
      ASSERT_TRUE(std::getline(in, line));
      std::istringstream vals(line);
      for (int i = 0; i < 64; ++i) ASSERT_TRUE(vals >> (*v)[i]) << line;
    }
    const LidarModel m = LidarModel::by_name(model);
    const Descriptor d = make_extractor(extractor, m, params == "{}" ? "" : params)->extract(scan_of(c));
    for (int i = 0; i < 64; ++i)
      EXPECT_EQ(std::memcmp(&d.q[i], &q[i], sizeof(float)), 0)
          << model << " " << extractor << " " << params << " q[" << i << "] " << d.q[i] << " vs " << q[i];
    w_err = std::max(w_err, static_cast<double>((d.w - w).cwiseAbs().maxCoeff()));
    ++cases;
  }
  EXPECT_EQ(cases, 18);
  EXPECT_LT(w_err, 5e-7);
}

}  // namespace
}  // namespace radiomap
