// The non-learned descriptor extractors ("fourier", "scancontext", "histogram") and make_extractor().
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/reloc/extractors.hpp"

namespace radiomap::reloc {
namespace {

constexpr int kDim = kDescriptorDim;

/// Scales v to unit L2 norm (left at zero when it is zero).
void normalize(DescriptorVector& v) {
  const float n = v.norm();
  if (n > 0.0f) v /= n;
}

/// Column c of a range image -> bin of a 64-bin profile over increasing azimuth [-180, 180).
std::vector<int> column_to_profile_bin(int cols) {
  std::vector<int> bin(static_cast<std::size_t>(cols));
  for (int c = 0; c < cols; ++c) {
    const double az = 180.0 - 360.0 * (c + 0.5) / cols;  // centre azimuth of column c [deg]
    int j = static_cast<int>(std::floor((az + 180.0) / 360.0 * kDim));
    bin[static_cast<std::size_t>(c)] = ((j % kDim) + kDim) % kDim;
  }
  return bin;
}

/// Splits a positive, finite double into its mantissa in [1, 2) (left in x) and its binary exponent (returned):
/// exact, so that a long product can be carried on without overflow.
inline std::int64_t take_exponent(double& x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const std::int64_t e = static_cast<std::int64_t>(bits >> 52) - 1023;
  bits = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1023} << 52);
  std::memcpy(&x, &bits, sizeof bits);
  return e;
}

/// The w of "fourier" and "histogram": per bin of a 64-bin azimuth profile, the mean of log(1 + range) over the
/// valid pixels of its columns (0 where a bin has none), scaled to unit L2 norm.
/// A bin's sum of logs is computed as the log of the product of its (1 + range) (one log per bin, not one per
/// pixel): per column the product over the rows in double, its exponent taken out every 8 rows (8 factors of at
/// most 1 + FLT_MAX stay below DBL_MAX), then the columns' mantissas and exponents multiplied / added per bin.
/// Every product is exact to a few double ulps, so the result is the exact mean to about 1e-15 before its
/// rounding to float (finer than the per-pixel float log1p and float sums it replaces).
class LogRangeProfile {
 public:
  explicit LogRangeProfile(int cols) : bin_(column_to_profile_bin(cols)) {}

  DescriptorVector operator()(const RangeImage& image) const {
    const std::size_t cols = static_cast<std::size_t>(image.cols);
    std::vector<double> prod(cols, 1.0);
    std::vector<std::int64_t> expo(cols, 0);
    std::vector<int> count(cols, 0);
    for (int r = 0; r < image.rows; ++r) {
      const float* row = &image.range[static_cast<std::size_t>(r) * cols];
      for (std::size_t c = 0; c < cols; ++c) {
        const bool valid = row[c] >= 0.0f;
        prod[c] *= valid ? 1.0 + static_cast<double>(row[c]) : 1.0;
        count[c] += valid;
      }
      if (r % 8 == 7 || r + 1 == image.rows)
        for (std::size_t c = 0; c < cols; ++c) expo[c] += take_exponent(prod[c]);
    }
    std::array<double, kDim> mant;
    mant.fill(1.0);
    std::array<std::int64_t, kDim> e{};
    std::array<int, kDim> n{};
    for (std::size_t c = 0; c < cols; ++c) {
      const std::size_t j = static_cast<std::size_t>(bin_[c]);
      mant[j] *= prod[c];  // both in [1, 2)
      e[j] += expo[c] + take_exponent(mant[j]);
      n[j] += count[c];
    }
    constexpr double kLn2 = 0.693147180559945309417;
    DescriptorVector w;
    for (std::size_t j = 0; j < static_cast<std::size_t>(kDim); ++j)
      w[static_cast<int>(j)] =
          n[j] > 0 ? static_cast<float>((std::log(mant[j]) + static_cast<double>(e[j]) * kLn2) / n[j]) : 0.0f;
    normalize(w);
    return w;
  }

 private:
  std::vector<int> bin_;  // column -> profile bin
};

void check_image(const RangeImage& image, const LidarModel& model, const char* who) {
  if (image.rows != model.rings || image.cols != model.azimuth_bins ||
      image.range.size() != static_cast<std::size_t>(image.rows) * image.cols)
    throw UsageError(std::string(who) + "::extract: range image is " + std::to_string(image.rows) + "x" +
                     std::to_string(image.cols) + ", the extractor's model '" + model.name + "' makes " +
                     std::to_string(model.rings) + "x" + std::to_string(model.azimuth_bins));
}

/// An extractor's parameters (a JSON object), read by the one validating JSON reader. They come from the caller
/// (command line, store manifest), so a bad one is a UsageError naming the extractor and the parameter.
class Params {
 public:
  Params(const std::string& extractor, const std::string& params_json, std::initializer_list<const char*> known)
      : reader_("extractor '" + extractor + "' parameters") {
    if (params_json.empty()) return;
    try {
      json_ = io::parse_json_object(params_json, reader_.source());
      reader_.known_keys(json_, known, "");
    } catch (const InputError& e) {
      throw UsageError(e.what());
    }
  }
  template <typename T>
  T get(const char* key, T fallback) const {
    try {
      reader_.read_into(json_, key, "", fallback);
    } catch (const InputError& e) {
      throw UsageError(e.what());
    }
    return fallback;
  }

 private:
  io::JsonReader reader_;
  nlohmann::json json_ = nlohmann::json::object();
};

// ---------------------------------------------------------------------------------------------------------------
class FourierExtractor final : public DescriptorExtractor {
 public:
  FourierExtractor(const LidarModel& model, const FourierConfig& cfg)
      : model_(model), cfg_(cfg), profile_(model.azimuth_bins) {
    if (model.rings < 1 || model.azimuth_bins < 8)
      throw UsageError("fourier extractor: model '" + model.name + "' needs rings >= 1, azimuth_bins >= 8");
    static const int kAllowed[] = {1, 2, 4, 8, 16, 32, 64};
    if (std::find(std::begin(kAllowed), std::end(kAllowed), cfg.bands) == std::end(kAllowed))
      throw UsageError("fourier extractor: bands must be one of 1, 2, 4, 8, 16, 32, 64 (got " +
                       std::to_string(cfg.bands) + ")");
    bands_ = cfg.bands;
    while (bands_ > model.rings) bands_ /= 2;  // a 16-ring model cannot have 32 bands; a planar one has 1
    freqs_ = kDim / bands_;
    if (cfg.sectors < 2 * freqs_)
      throw UsageError("fourier extractor: sectors must be >= " + std::to_string(2 * freqs_) + " for " +
                       std::to_string(bands_) + " bands (got " + std::to_string(cfg.sectors) + ")");
    if (!(cfg.magnitude_power > 0.0 && cfg.magnitude_power <= 2.0))
      throw UsageError("fourier extractor: magnitude_power must be in (0, 2]");
    if (cfg.candidates < 0 || cfg.candidates > 1000)
      throw UsageError("fourier extractor: candidates must be in [0, 1000] (got " + std::to_string(cfg.candidates) +
                       ")");
    if (!(cfg.profile_power > 0.0 && cfg.profile_power <= 4.0))
      throw UsageError("fourier extractor: profile_power must be in (0, 4]");
    if (!(cfg.q_power >= 0.0 && cfg.q_power <= 4.0)) throw UsageError("fourier extractor: q_power must be in [0, 4]");
    const int cols = model.azimuth_bins;
    col_sector_.resize(static_cast<std::size_t>(cols));
    for (int c = 0; c < cols; ++c)
      col_sector_[static_cast<std::size_t>(c)] = static_cast<int>(static_cast<long long>(c) * cfg.sectors / cols);
    row_band_.resize(static_cast<std::size_t>(model.rings));
    for (int r = 0; r < model.rings; ++r) row_band_[static_cast<std::size_t>(r)] = r * bands_ / model.rings;
    cos_t_.resize(static_cast<std::size_t>(freqs_) * cfg.sectors);  // [s][k]
    sin_t_.resize(cos_t_.size());
    for (int k = 0; k < freqs_; ++k)
      for (int s = 0; s < cfg.sectors; ++s) {
        const double a = 2.0 * kPi * k * s / cfg.sectors;
        cos_t_[static_cast<std::size_t>(s) * freqs_ + k] = static_cast<float>(std::cos(a));
        sin_t_[static_cast<std::size_t>(s) * freqs_ + k] = static_cast<float>(std::sin(a));
      }
  }

  std::string name() const override { return "fourier"; }
  std::string params_json() const override {
    nlohmann::json j;
    j["bands"] = cfg_.bands;
    j["sectors"] = cfg_.sectors;
    j["magnitude_power"] = cfg_.magnitude_power;
    j["max_pool"] = cfg_.max_pool;
    j["log_range"] = cfg_.log_range;
    j["candidates"] = cfg_.candidates;  // always: an absent key reads back as the default (two-stage)
    if (cfg_.candidates > 0) {
      j["profile_power"] = cfg_.profile_power;
      j["q_power"] = cfg_.q_power;
    }
    return j.dump();
  }
  RangeImage project(const LidarScan& scan) const override { return project_to_range_image(scan, model_); }

  Descriptor extract(const RangeImage& image) const override {
    check_image(image, model_, "fourier");
    const std::vector<float> cell = cfg_.max_pool && !cfg_.log_range ? max_range_cells(image) : pooled_cells(image);
    Descriptor d;
    // q: |DFT_k| per band (a yaw is a circular shift of the sectors: only the phases change). The freqs_ sums of a
    // band run side by side (each still over s = 0 .. S-1 in order: the same float sums as one at a time).
    const int S = cfg_.sectors;
    const std::size_t F = static_cast<std::size_t>(freqs_);
    std::vector<float> re(F), im(F);
    for (int b = 0; b < bands_; ++b) {
      const float* x = &cell[static_cast<std::size_t>(b) * S];
      std::fill(re.begin(), re.end(), 0.0f);
      std::fill(im.begin(), im.end(), 0.0f);
      for (int s = 0; s < S; ++s) {
        const float xs = x[s];
        const float* cs = &cos_t_[static_cast<std::size_t>(s) * F];
        const float* sn = &sin_t_[static_cast<std::size_t>(s) * F];
        for (std::size_t k = 0; k < F; ++k) {
          re[k] += xs * cs[k];
          im[k] += xs * sn[k];
        }
      }
      for (std::size_t k = 0; k < F; ++k) {
        const float mag = std::sqrt(re[k] * re[k] + im[k] * im[k]) / static_cast<float>(S);
        // pow(mag, 1) is mag exactly: skip the call for the default power.
        d.q[b * freqs_ + static_cast<int>(k)] =
            cfg_.magnitude_power == 1.0 ? mag : static_cast<float>(std::pow(mag, cfg_.magnitude_power));
      }
    }
    normalize(d.q);
    d.w = profile_(image);
    if (cfg_.candidates > 0) {  // the second stage's profile: per sector the max cell over the bands, ^ profile_power
      d.code.assign(static_cast<std::size_t>(S), 0.0f);
      for (int b = 0; b < bands_; ++b)
        for (int s = 0; s < S; ++s)
          d.code[static_cast<std::size_t>(s)] =
              std::max(d.code[static_cast<std::size_t>(s)], cell[static_cast<std::size_t>(b) * S + s]);
      if (cfg_.profile_power != 1.0)
        for (float& v : d.code) v = v > 0.0f ? static_cast<float>(std::pow(v, cfg_.profile_power)) : 0.0f;
    }
    return d;
  }

  std::size_t rerank_candidates() const override { return static_cast<std::size_t>(cfg_.candidates); }

  DescriptorComparison compare(const Descriptor& reference, const Descriptor& query) const override {
    return {rerank_distance(reference, query), yaw_between(reference, query)};
  }

  double rerank_distance(const Descriptor& reference, const Descriptor& query) const override {
    const double dq = (reference.q - query.q).norm();
    if (cfg_.candidates <= 0) return dq;
    const std::size_t S = static_cast<std::size_t>(cfg_.sectors);
    if (reference.code.size() != S || query.code.size() != S)
      throw UsageError("fourier: a two-stage comparison needs both descriptors' " + std::to_string(S) +
                       "-sector profiles (code of " +
                       std::to_string(std::min(reference.code.size(), query.code.size())) + " values)");
    // The reference's profile written twice in a row, so that a shift is a contiguous offset (no modulo); the
    // sectors each scan saw as bytes (1 = seen), the reference's twice as well.
    std::vector<float> ref2(2 * S);
    std::vector<std::uint8_t> seen_ref2(2 * S), seen_query(S);
    for (std::size_t j = 0; j < S; ++j) {
      ref2[j] = ref2[j + S] = reference.code[j];
      seen_ref2[j] = seen_ref2[j + S] = reference.code[j] > 0.0f;
      seen_query[j] = query.code[j] > 0.0f;
    }
    const float* c = query.code.data();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t shift = 0; shift < S; ++shift) {
      const float* a = &ref2[shift];
      const std::uint8_t* sa = &seen_ref2[shift];
      // Empty sectors are 0: a sector seen by one scan only costs its whole value (a partial field of view turned
      // away from the other's is no match), one seen by neither costs nothing and is not counted.
      // Eight partial sums in a fixed order (vectorisable, and the same result on every run).
      float part[8] = {};
      std::size_t j = 0;
      for (; j + 8 <= S; j += 8)
        for (std::size_t l = 0; l < 8; ++l) part[l] += std::fabs(a[j + l] - c[j + l]);
      for (; j < S; ++j) part[0] += std::fabs(a[j] - c[j]);
      unsigned seen = 0;
      for (std::size_t k = 0; k < S; ++k) seen += sa[k] | seen_query[k];
      const float sum = ((part[0] + part[1]) + (part[2] + part[3])) + ((part[4] + part[5]) + (part[6] + part[7]));
      if (seen > 0) best = std::min(best, static_cast<double>(sum) / seen);
    }
    // Two empty profiles: no evidence, ranked after every comparable candidate.
    if (!std::isfinite(best)) return std::numeric_limits<double>::max();
    return cfg_.q_power == 0.0 ? best : best * std::pow(dq, cfg_.q_power);
  }

  double yaw_between(const Descriptor& reference, const Descriptor& query) const override {
    return yaw_from_masked_profiles(reference.w, query.w);
  }

 private:
  /// The default cells (max_pool, ranges in metres): per band, the max over its rows column by column, then
  /// over each sector's columns. 0 where a cell is empty (an empty pixel, -1, never wins a max against 0).
  std::vector<float> max_range_cells(const RangeImage& image) const {
    const int S = cfg_.sectors;
    const std::size_t cols = static_cast<std::size_t>(image.cols);
    std::vector<float> cell(static_cast<std::size_t>(bands_) * S, 0.0f);
    std::vector<float> colmax(cols);
    for (int r0 = 0; r0 < image.rows;) {
      const int b = row_band_[static_cast<std::size_t>(r0)];
      std::fill(colmax.begin(), colmax.end(), 0.0f);
      int r = r0;
      for (; r < image.rows && row_band_[static_cast<std::size_t>(r)] == b; ++r) {
        const float* row = &image.range[static_cast<std::size_t>(r) * cols];
        for (std::size_t c = 0; c < cols; ++c) colmax[c] = std::max(colmax[c], row[c]);
      }
      float* band = &cell[static_cast<std::size_t>(b) * S];
      for (std::size_t c = 0; c < cols; ++c) {
        float& v = band[col_sector_[c]];
        v = std::max(v, colmax[c]);
      }
      r0 = r;
    }
    return cell;
  }

  /// The other cells: the max or the mean of the valid pixels, of the range or of log(1 + range).
  std::vector<float> pooled_cells(const RangeImage& image) const {
    const int S = cfg_.sectors;
    std::vector<float> cell(static_cast<std::size_t>(bands_) * S, 0.0f);
    std::vector<int> count(cell.size(), 0);
    for (int r = 0; r < image.rows; ++r) {
      const float* row = &image.range[static_cast<std::size_t>(r) * image.cols];
      const std::size_t base = static_cast<std::size_t>(row_band_[static_cast<std::size_t>(r)]) * S;
      for (int c = 0; c < image.cols; ++c) {
        const float v = row[c];
        if (v < 0.0f) continue;
        const float cv = cfg_.log_range ? std::log1p(v) : v;
        const std::size_t k = base + static_cast<std::size_t>(col_sector_[static_cast<std::size_t>(c)]);
        if (cfg_.max_pool)
          cell[k] = std::max(cell[k], cv);
        else
          cell[k] += cv;
        ++count[k];
      }
    }
    if (!cfg_.max_pool)
      for (std::size_t k = 0; k < cell.size(); ++k)
        if (count[k] > 0) cell[k] /= static_cast<float>(count[k]);
    return cell;
  }

  LidarModel model_;
  FourierConfig cfg_;
  LogRangeProfile profile_;
  int bands_ = 1;
  int freqs_ = kDim;
  std::vector<int> col_sector_, row_band_;
  std::vector<float> cos_t_, sin_t_;  // cos / sin(2 pi k s / sectors), [s][k]
};

// ---------------------------------------------------------------------------------------------------------------
class ScanContextExtractor final : public DescriptorExtractor {
 public:
  ScanContextExtractor(const LidarModel& model, const ScanContextConfig& cfg) : model_(model), cfg_(cfg) {
    if (cfg.rings < 2 || cfg.rings > kDim) throw UsageError("scancontext extractor: rings must be in [2, 64]");
    if (cfg.sectors < 8 || cfg.sectors > 720) throw UsageError("scancontext extractor: sectors must be in [8, 720]");
    if (!(cfg.max_radius_m > 0.0)) throw UsageError("scancontext extractor: max_radius_m must be > 0");
    if (cfg.candidates < 1 || cfg.candidates > 1000)
      throw UsageError("scancontext extractor: candidates must be in [1, 1000]");
    if (model.rings < 1 || model.azimuth_bins < 8)
      throw UsageError("scancontext extractor: model '" + model.name + "' needs rings >= 1, azimuth_bins >= 8");
    const int cols = model.azimuth_bins;
    col_wbin_ = column_to_profile_bin(cols);
    col_sector_.resize(static_cast<std::size_t>(cols));
    for (int c = 0; c < cols; ++c) {  // sector of increasing azimuth over [-180, 180), as the 64-bin profile
      const double az = 180.0 - 360.0 * (c + 0.5) / cols;
      const int j = static_cast<int>(std::floor((az + 180.0) / 360.0 * cfg.sectors));
      col_sector_[static_cast<std::size_t>(c)] = ((j % cfg.sectors) + cfg.sectors) % cfg.sectors;
    }
    row_sin_el_.resize(static_cast<std::size_t>(model.rings));
    row_cos_el_.resize(row_sin_el_.size());
    for (int r = 0; r < model.rings; ++r) {
      const double el = model.ring_elevation_deg(model.rings - 1 - r) * kPi / 180.0;
      row_sin_el_[static_cast<std::size_t>(r)] = static_cast<float>(std::sin(el));
      row_cos_el_[static_cast<std::size_t>(r)] = static_cast<float>(std::cos(el));
    }
  }
  std::string name() const override { return "scancontext"; }
  std::string params_json() const override {
    nlohmann::json j;
    j["rings"] = cfg_.rings;
    j["sectors"] = cfg_.sectors;
    j["max_radius_m"] = cfg_.max_radius_m;
    j["height_offset_m"] = cfg_.height_offset_m;
    j["candidates"] = cfg_.candidates;
    return j.dump();
  }
  RangeImage project(const LidarScan& scan) const override { return project_to_range_image(scan, model_); }

  Descriptor extract(const RangeImage& image) const override {
    check_image(image, model_, "scancontext");
    const int R = cfg_.rings, S = cfg_.sectors;
    const bool planar = model_.rings == 1;
    Descriptor d;
    d.code.assign(static_cast<std::size_t>(R) * S, 0.0f);                // ring-major: the Scan Context matrix
    std::vector<float> wcell(static_cast<std::size_t>(R) * kDim, 0.0f);  // the same on 64 sectors, for w
    const float inv_dr = static_cast<float>(R / cfg_.max_radius_m);
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const float v = image.at(r, c);
        if (v < 0.0f) continue;
        const float rho = v * row_cos_el_[static_cast<std::size_t>(r)];
        const int ring = static_cast<int>(rho * inv_dr);
        if (ring >= R) continue;
        const float h = planar ? 1.0f
                               : std::max(0.0f, v * row_sin_el_[static_cast<std::size_t>(r)] +
                                                    static_cast<float>(cfg_.height_offset_m));
        float& cv = d.code[static_cast<std::size_t>(ring) * S +
                           static_cast<std::size_t>(col_sector_[static_cast<std::size_t>(c)])];
        cv = std::max(cv, h);
        float& wv = wcell[static_cast<std::size_t>(ring) * kDim +
                          static_cast<std::size_t>(col_wbin_[static_cast<std::size_t>(c)])];
        wv = std::max(wv, h);
      }
    }
    for (int i = 0; i < R; ++i) {  // ring key: the occupied fraction of each ring (yaw-invariant)
      int occupied = 0;
      for (int j = 0; j < S; ++j) occupied += d.code[static_cast<std::size_t>(i) * S + j] > 0.0f;
      d.q[i] = static_cast<float>(occupied) / static_cast<float>(S);
    }
    for (int j = 0; j < kDim; ++j) {  // sector key: shifts with yaw
      float sum = 0.0f;
      for (int i = 0; i < R; ++i) sum += wcell[static_cast<std::size_t>(i) * kDim + j];
      d.w[j] = sum / static_cast<float>(R);
    }
    normalize(d.w);
    return d;
  }

  std::size_t rerank_candidates() const override { return static_cast<std::size_t>(cfg_.candidates); }

  DescriptorComparison compare(const Descriptor& reference, const Descriptor& query) const override {
    const int R = cfg_.rings, S = cfg_.sectors;
    const std::size_t n = static_cast<std::size_t>(R) * S;
    if (reference.code.size() != n || query.code.size() != n)
      throw UsageError("scancontext: a descriptor without its " + std::to_string(R) + " x " + std::to_string(S) +
                       " matrix (code of " + std::to_string(std::min(reference.code.size(), query.code.size())) +
                       " values)");
    // Column norms once; d(shift) for every shift (the paper's exhaustive column-shift search).
    std::vector<double> nr(static_cast<std::size_t>(S), 0.0), nq(static_cast<std::size_t>(S), 0.0);
    for (int j = 0; j < S; ++j)
      for (int i = 0; i < R; ++i) {
        const double a = reference.code[static_cast<std::size_t>(i) * S + j];
        const double b = query.code[static_cast<std::size_t>(i) * S + j];
        nr[static_cast<std::size_t>(j)] += a * a;
        nq[static_cast<std::size_t>(j)] += b * b;
      }
    for (int j = 0; j < S; ++j) {
      nr[static_cast<std::size_t>(j)] = std::sqrt(nr[static_cast<std::size_t>(j)]);
      nq[static_cast<std::size_t>(j)] = std::sqrt(nq[static_cast<std::size_t>(j)]);
    }
    std::vector<double> dist(static_cast<std::size_t>(S), 1.0);
    for (int shift = 0; shift < S; ++shift) {
      double sim = 0.0;
      int valid = 0;
      for (int j = 0; j < S; ++j) {
        const int jr = (j + shift) % S;  // the reference's column that the query's column j is compared with
        const double a = nr[static_cast<std::size_t>(jr)], b = nq[static_cast<std::size_t>(j)];
        if (a <= 0.0 || b <= 0.0) continue;
        double dot = 0.0;
        for (int i = 0; i < R; ++i)
          dot += static_cast<double>(reference.code[static_cast<std::size_t>(i) * S + jr]) *
                 query.code[static_cast<std::size_t>(i) * S + j];
        sim += dot / (a * b);
        ++valid;
      }
      if (valid > 0) dist[static_cast<std::size_t>(shift)] = 1.0 - sim / valid;
    }
    int best = 0;
    for (int shift = 1; shift < S; ++shift)
      if (dist[static_cast<std::size_t>(shift)] < dist[static_cast<std::size_t>(best)]) best = shift;
    // A query column j matches the reference's column j + shift: the query sensor is turned by shift sectors.
    const double dm = dist[static_cast<std::size_t>((best + S - 1) % S)], d0 = dist[static_cast<std::size_t>(best)],
                 dp = dist[static_cast<std::size_t>((best + 1) % S)];
    const double curv = dm - 2.0 * d0 + dp;
    const double offset = curv > 0.0 ? std::clamp(0.5 * (dm - dp) / curv, -0.5, 0.5) : 0.0;
    double yaw = (best + offset) * 2.0 * kPi / S;
    while (yaw > kPi) yaw -= 2.0 * kPi;
    while (yaw <= -kPi) yaw += 2.0 * kPi;
    return {d0, yaw};
  }

  double yaw_between(const Descriptor& reference, const Descriptor& query) const override {
    const std::size_t n = static_cast<std::size_t>(cfg_.rings) * cfg_.sectors;
    if (reference.code.size() == n && query.code.size() == n) return compare(reference, query).yaw_rad;
    return yaw_from_masked_profiles(reference.w, query.w);
  }

 private:
  LidarModel model_;
  ScanContextConfig cfg_;
  std::vector<int> col_wbin_, col_sector_;
  std::vector<float> row_sin_el_, row_cos_el_;
};

// ---------------------------------------------------------------------------------------------------------------
/// "histogram": the plain baseline of the evaluation: q = the histogram of ranges (64 bins over
/// [0, max_range_m], normalised), w = the 64-bin azimuth profile of mean log range (as "fourier").
class HistogramExtractor final : public DescriptorExtractor {
 public:
  HistogramExtractor(const LidarModel& model, double max_range_m)
      : model_(model), max_range_m_(max_range_m), profile_(model.azimuth_bins) {
    if (!(max_range_m > 0.0)) throw UsageError("histogram extractor: max_range_m must be > 0");
  }
  std::string name() const override { return "histogram"; }
  std::string params_json() const override {
    nlohmann::json j;
    j["max_range_m"] = max_range_m_;
    return j.dump();
  }
  RangeImage project(const LidarScan& scan) const override { return project_to_range_image(scan, model_); }
  Descriptor extract(const RangeImage& image) const override {
    check_image(image, model_, "histogram");
    Descriptor d;
    for (const float v : image.range) {
      if (v < 0.0f) continue;
      d.q[std::min(kDim - 1, static_cast<int>(v / max_range_m_ * kDim))] += 1.0f;
    }
    normalize(d.q);
    d.w = profile_(image);
    return d;
  }
  double yaw_between(const Descriptor& reference, const Descriptor& query) const override {
    return yaw_from_masked_profiles(reference.w, query.w);
  }

 private:
  LidarModel model_;
  double max_range_m_;
  LogRangeProfile profile_;
};

}  // namespace

// Circular cross-correlation c(s) = sum_j w_ref[j + s] w_query[j] = (1/N) sum_k W_ref(k) conj(W_q(k)) e^{2 pi i k s/N}:
// integer argmax, then the band-limited (trigonometric) interpolation of c maximised on a 0.005-bin grid.
// Masked normalised cross-correlation over the bins valid (> 0) in both profiles; w_ref is read at fractional
// positions by linear interpolation between two valid bins.
double yaw_from_masked_profiles(const DescriptorVector& w_ref, const DescriptorVector& w_query) {
  constexpr int N = kDim;
  int valid_ref = 0, valid_q = 0;
  for (int j = 0; j < N; ++j) {
    valid_ref += w_ref[j] > 0.0f;
    valid_q += w_query[j] > 0.0f;
  }
  const int kMinOverlap = std::max(6, std::min(valid_ref, valid_q) / 2);
  auto score = [&](double s) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    int n = 0;
    const double fl = std::floor(s);
    const double f = s - fl;
    const int i0 = static_cast<int>(fl);
    for (int j = 0; j < N; ++j) {
      const double b = w_query[j];
      if (!(b > 0.0)) continue;
      const double r0 = w_ref[(((j + i0) % N) + N) % N], r1 = w_ref[(((j + i0 + 1) % N) + N) % N];
      if (!(r0 > 0.0) || (f > 0.0 && !(r1 > 0.0))) continue;
      const double a = r0 + f * (r1 - r0);
      sa += a;
      sb += b;
      saa += a * a;
      sbb += b * b;
      sab += a * b;
      ++n;
    }
    if (n < kMinOverlap) return -2.0;
    const double va = saa - sa * sa / n, vb = sbb - sb * sb / n;
    if (va <= 1e-12 || vb <= 1e-12) return -2.0;
    return (sab - sa * sb / n) / std::sqrt(va * vb);
  };
  int best_s = 0;
  double best = -3.0;
  for (int s = 0; s < N; ++s) {
    const double c = score(s);
    if (c > best) {
      best = c;
      best_s = s;
    }
  }
  double s_best = best_s;
  for (double s = best_s - 1.0; s <= best_s + 1.0 + 1e-9; s += 0.02) {
    const double c = score(s);
    if (c > best) {
      best = c;
      s_best = s;
    }
  }
  double yaw = s_best * 2.0 * kPi / N;
  while (yaw > kPi) yaw -= 2.0 * kPi;
  while (yaw <= -kPi) yaw += 2.0 * kPi;
  return yaw;
}

double yaw_from_profiles(const DescriptorVector& w_ref, const DescriptorVector& w_query) {
  constexpr int N = kDim;
  int best_s = 0;
  double best = -1e300;
  for (int s = 0; s < N; ++s) {
    double c = 0.0;
    for (int j = 0; j < N; ++j) c += static_cast<double>(w_ref[(j + s) % N]) * w_query[j];
    if (c > best) {
      best = c;
      best_s = s;
    }
  }
  // Cross-power spectrum P_k = W_ref(k) conj(W_q(k)), k = 0..N/2.
  std::array<double, N / 2 + 1> pre{}, pim{};
  for (int k = 0; k <= N / 2; ++k) {
    double ar = 0, ai = 0, br = 0, bi = 0;
    for (int j = 0; j < N; ++j) {
      const double a = -2.0 * kPi * k * j / N;
      ar += w_ref[j] * std::cos(a);
      ai += w_ref[j] * std::sin(a);
      br += w_query[j] * std::cos(a);
      bi += w_query[j] * std::sin(a);
    }
    pre[static_cast<std::size_t>(k)] = ar * br + ai * bi;  // (a)(conj b)
    pim[static_cast<std::size_t>(k)] = ai * br - ar * bi;
  }
  auto corr = [&](double s) {
    double c = pre[0];
    for (int k = 1; k < N / 2; ++k) {
      const double a = 2.0 * kPi * k * s / N;
      c += 2.0 * (pre[static_cast<std::size_t>(k)] * std::cos(a) - pim[static_cast<std::size_t>(k)] * std::sin(a));
    }
    c += pre[N / 2] * std::cos(kPi * s);
    return c;
  };
  double s_best = best_s, c_best = corr(best_s);
  for (double s = best_s - 1.0; s <= best_s + 1.0; s += 0.005) {
    const double c = corr(s);
    if (c > c_best) {
      c_best = c;
      s_best = s;
    }
  }
  double yaw = s_best * 2.0 * kPi / N;
  while (yaw > kPi) yaw -= 2.0 * kPi;
  while (yaw <= -kPi) yaw += 2.0 * kPi;
  return yaw;
}

std::unique_ptr<DescriptorExtractor> make_fourier_extractor(const LidarModel& model, const FourierConfig& cfg) {
  return std::make_unique<FourierExtractor>(model, cfg);
}

std::unique_ptr<DescriptorExtractor> make_scancontext_extractor(const LidarModel& model, const ScanContextConfig& cfg) {
  return std::make_unique<ScanContextExtractor>(model, cfg);
}

}  // namespace radiomap::reloc

namespace radiomap {

std::vector<std::string> extractor_names() { return {"fourier", "histogram", "onnx", "scancontext"}; }

std::unique_ptr<DescriptorExtractor> make_extractor(const std::string& name, const LidarModel& model,
                                                    const std::string& params_json) {
  using namespace reloc;
  if (name == "fourier") {
    const Params j(
        name, params_json,
        {"bands", "sectors", "magnitude_power", "max_pool", "log_range", "candidates", "profile_power", "q_power"});
    FourierConfig cfg;
    cfg.bands = j.get("bands", cfg.bands);
    cfg.sectors = j.get("sectors", cfg.sectors);
    cfg.magnitude_power = j.get("magnitude_power", cfg.magnitude_power);
    cfg.max_pool = j.get("max_pool", cfg.max_pool);
    cfg.log_range = j.get("log_range", cfg.log_range);
    cfg.candidates = j.get("candidates", cfg.candidates);
    cfg.profile_power = j.get("profile_power", cfg.profile_power);
    cfg.q_power = j.get("q_power", cfg.q_power);
    return make_fourier_extractor(model, cfg);
  }
  if (name == "scancontext") {
    const Params j(name, params_json, {"rings", "sectors", "max_radius_m", "height_offset_m", "candidates"});
    ScanContextConfig cfg;
    cfg.rings = j.get("rings", cfg.rings);
    cfg.sectors = j.get("sectors", cfg.sectors);
    cfg.candidates = j.get("candidates", cfg.candidates);
    cfg.max_radius_m = j.get("max_radius_m", cfg.max_radius_m);
    cfg.height_offset_m = j.get("height_offset_m", cfg.height_offset_m);
    return make_scancontext_extractor(model, cfg);
  }
  if (name == "histogram") {
    const Params j(name, params_json, {"max_range_m"});
    return std::make_unique<HistogramExtractor>(model, j.get("max_range_m", model.max_range_m));
  }
  if (name == "onnx") {
    const Params j(name, params_json, {"model_path"});
    OnnxConfig cfg;
    cfg.model_path = j.get("model_path", std::string());
    if (cfg.model_path.empty()) throw UsageError("extractor 'onnx' needs the parameter 'model_path'");
    return make_onnx_extractor(model, cfg);
  }
  throw UsageError("unknown descriptor extractor '" + name + "' (known: fourier, histogram, onnx, scancontext)");
}

}  // namespace radiomap
