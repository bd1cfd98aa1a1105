// Spherical projection of a scan to a range image (method.md (A) 1; convention in reloc/extractors.hpp).
// One pass over the points, straight into the image: 4 points at a time (SSE2) get their squared range, range and
// column (fast_atan2_4, bit for bit the scalar fast_atan2), then each is written into its pixel; the row (the
// point's ring, or its elevation) and the nearest-return rule are per point. Same bits as a point-by-point loop.
#include <algorithm>
#include <cmath>
#include <vector>

#include "fastmath.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/extractors.hpp"

namespace radiomap::reloc {
namespace {

constexpr float kRadToDeg = 57.2957795130823f;

/// The model's row geometry, and the row of one point (-1: outside the elevation FOV or a ring it lacks).
struct RowOf {
  explicit RowOf(const LidarModel& model, bool use_ring) : rings(model.rings), use_ring(use_ring) {
    el_min = static_cast<float>(model.elevation_min_deg);
    spacing = model.rings > 1
                  ? static_cast<float>((model.elevation_max_deg - model.elevation_min_deg) / (model.rings - 1))
                  : 0.0f;
    // Uneven rings (an elevation table): ring k takes the elevations between the midpoints to its neighbours
    // (half a spacing beyond the first and last ring), ring_of_elevation() semantics.
    if (!model.ring_elevations_deg.empty() && model.rings > 1) {
      const auto& t = model.ring_elevations_deg;
      bounds.push_back(static_cast<float>(t[0] - 0.5 * (t[1] - t[0])));
      for (std::size_t k = 1; k < t.size(); ++k) bounds.push_back(static_cast<float>(0.5 * (t[k - 1] + t[k])));
      bounds.push_back(static_cast<float>(t.back() + 0.5 * (t.back() - t[t.size() - 2])));
    }
  }
  /// ring_of_elevation() semantics, inlined for speed; rho2 = x^2 + y^2.
  int operator()(const LidarScan& scan, std::size_t i, float rho2) const {
    int ring;
    if (use_ring) {
      ring = scan.ring[i];
      if (ring >= rings) return -1;
    } else {
      const float el = detail::fast_atan2(scan.points[i].z(), std::sqrt(rho2)) * kRadToDeg;
      if (rings == 1) {
        if (std::fabs(el - el_min) > 1.0f) return -1;
        ring = 0;
      } else if (!bounds.empty()) {
        if (!(el >= bounds.front() && el <= bounds.back())) return -1;
        const auto it = std::upper_bound(bounds.begin() + 1, bounds.end() - 1, el);
        ring = static_cast<int>(it - bounds.begin()) - 1;
      } else {
        const long r = std::lround((el - el_min) / spacing);
        if (r < 0 || r >= rings) return -1;
        ring = static_cast<int>(r);
      }
    }
    return rings - 1 - ring;
  }
  int rings;
  bool use_ring;
  float el_min = 0.0f, spacing = 0.0f;
  std::vector<float> bounds;
};

/// Keeps the nearest return of a pixel.
inline void keep_nearest(float& px, float range) {
  if (px < 0.0f || range < px) px = range;
}

}  // namespace

RangeImage project_to_range_image(const LidarScan& scan, const LidarModel& model) {
  if (model.rings < 1 || model.azimuth_bins < 8)
    throw UsageError("project_to_range_image: model '" + model.name + "' needs rings >= 1 and azimuth_bins >= 8");
  RangeImage img;
  img.rows = model.rings;
  img.cols = model.azimuth_bins;
  // The points come column by column (a spinning sensor's order), so consecutive writes go to the same column of
  // every row: rows 4 KiB apart (1024 columns) share one set of the L1 cache and evict each other. The image is
  // therefore written with its rows padded by one cache line, then copied row by row. The padded image is the
  // calling thread's own, kept from one scan to the next (no allocation, no fresh pages per scan).
  const std::size_t stride = static_cast<std::size_t>(img.cols) + 16;
  thread_local std::vector<float> padded;
  padded.assign(static_cast<std::size_t>(img.rows) * stride, RangeImage::kEmpty);

  const RowOf row_of(model, scan.ring.size() == scan.points.size() && !scan.points.empty());
  const float min_r2 = static_cast<float>(model.min_range_m * model.min_range_m);
  const float max_r2 = static_cast<float>(model.max_range_m * model.max_range_m);
  const float cols_per_deg = static_cast<float>(img.cols) / 360.0f;
  const int cols = img.cols;
  float* const image = padded.data();
  auto clamp_col = [cols](int col) { return col >= cols ? cols - 1 : (col < 0 ? 0 : col); };

  const std::size_t n = scan.points.size();
  std::size_t i = 0;
#if defined(RADIOMAP_FASTMATH_SSE2)
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points must be packed x, y, z");
  const float* xyz = n > 0 ? scan.points[0].data() : nullptr;
  const __m128 v_min_r2 = _mm_set1_ps(min_r2), v_max_r2 = _mm_set1_ps(max_r2);
  const __m128 v_180 = _mm_set1_ps(180.0f), v_rad_to_deg = _mm_set1_ps(kRadToDeg),
               v_cols_per_deg = _mm_set1_ps(cols_per_deg), v_last_col = _mm_set1_ps(static_cast<float>(cols - 1));
  const __m128i v_rings = _mm_set1_epi32(model.rings), v_last_ring = _mm_set1_epi32(model.rings - 1),
                v_stride = _mm_set1_epi32(static_cast<int>(stride));
  alignas(16) float rho2_l[4], range_l[4];
  alignas(16) int col_l[4], idx_l[4];
  for (; i + 4 <= n; i += 4) {
    // 4 packed points (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3) -> x, y, z lanes.
    const __m128 a = _mm_loadu_ps(xyz + 3 * i), b = _mm_loadu_ps(xyz + 3 * i + 4), c = _mm_loadu_ps(xyz + 3 * i + 8);
    const __m128 t0 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 2, 1));  // y0 z0 y1 z1
    const __m128 t1 = _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3
    const __m128 x = _mm_shuffle_ps(a, t1, _MM_SHUFFLE(2, 0, 3, 0));
    const __m128 y = _mm_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 1, 2, 0));
    const __m128 z = _mm_shuffle_ps(t0, c, _MM_SHUFFLE(3, 0, 3, 1));
    const __m128 rho2 = _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y));
    const __m128 r2 = _mm_add_ps(rho2, _mm_mul_ps(z, z));
    int valid = _mm_movemask_ps(_mm_and_ps(_mm_cmpge_ps(r2, v_min_r2), _mm_cmple_ps(r2, v_max_r2)));  // NaN: no
    if (valid == 0) continue;
    const __m128 az = _mm_mul_ps(detail::fast_atan2_4(y, x), v_rad_to_deg);  // (-180, 180]
    // Clamped to [0, cols - 1] before the truncation: the same column as truncating, then clamping.
    const __m128i col = _mm_cvttps_epi32(
        _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(v_180, az), v_cols_per_deg), _mm_setzero_ps()), v_last_col));
    _mm_store_ps(range_l, _mm_sqrt_ps(r2));
    if (row_of.use_ring) {  // row = rings - 1 - ring, pixel = row * stride + col, all 4 at once
      const __m128i ring =
          _mm_unpacklo_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&scan.ring[i])), _mm_setzero_si128());
      valid &= _mm_movemask_ps(_mm_castsi128_ps(_mm_cmplt_epi32(ring, v_rings)));
      _mm_store_si128(reinterpret_cast<__m128i*>(idx_l),
                      _mm_add_epi32(detail::mullo_epi32(_mm_sub_epi32(v_last_ring, ring), v_stride), col));
      for (int k = 0; valid != 0; ++k, valid >>= 1)
        if (valid & 1) keep_nearest(image[idx_l[k]], range_l[k]);
    } else {
      _mm_store_si128(reinterpret_cast<__m128i*>(col_l), col);
      _mm_store_ps(rho2_l, rho2);
      for (int k = 0; valid != 0; ++k, valid >>= 1) {
        if (!(valid & 1)) continue;
        const int row = row_of(scan, i + static_cast<std::size_t>(k), rho2_l[k]);
        if (row >= 0) keep_nearest(image[static_cast<std::size_t>(row) * stride + col_l[k]], range_l[k]);
      }
    }
  }
#endif
  for (; i < n; ++i) {  // the same arithmetic, one point at a time
    const Eigen::Vector3f& p = scan.points[i];
    const float rho2 = p.x() * p.x() + p.y() * p.y();
    const float r2 = rho2 + p.z() * p.z();
    if (!(r2 >= min_r2 && r2 <= max_r2)) continue;  // also drops NaN
    const int row = row_of(scan, i, rho2);
    if (row < 0) continue;
    const float az = detail::fast_atan2(p.y(), p.x()) * kRadToDeg;  // (-180, 180]
    const int col = clamp_col(static_cast<int>((180.0f - az) * cols_per_deg));
    keep_nearest(image[static_cast<std::size_t>(row) * stride + col], std::sqrt(r2));
  }
  img.range.resize(static_cast<std::size_t>(img.rows) * img.cols);
  for (int r = 0; r < img.rows; ++r)
    std::copy_n(&padded[static_cast<std::size_t>(r) * stride], img.cols,
                &img.range[static_cast<std::size_t>(r) * img.cols]);
  return img;
}

}  // namespace radiomap::reloc
