// Spherical projection of a scan to a range image (method.md (A) 1; convention in reloc/extractors.hpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "fastmath.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/extractors.hpp"

namespace radiomap::reloc {

RangeImage project_to_range_image(const LidarScan& scan, const LidarModel& model) {
  if (model.rings < 1 || model.azimuth_bins < 8)
    throw UsageError("project_to_range_image: model '" + model.name + "' needs rings >= 1 and azimuth_bins >= 8");
  RangeImage img;
  img.rows = model.rings;
  img.cols = model.azimuth_bins;
  img.range.assign(static_cast<std::size_t>(img.rows) * img.cols, RangeImage::kEmpty);

  constexpr float kRadToDeg = 57.2957795130823f;
  const bool use_ring = scan.ring.size() == scan.points.size() && !scan.points.empty();
  const float min_r2 = static_cast<float>(model.min_range_m * model.min_range_m);
  const float max_r2 = static_cast<float>(model.max_range_m * model.max_range_m);
  const float cols_per_deg = static_cast<float>(img.cols) / 360.0f;
  // Elevation -> row: rings uniformly spaced from min to max; ring_of_elevation() semantics, inlined for speed.
  const float el_min = static_cast<float>(model.elevation_min_deg);
  const float spacing =
      model.rings > 1 ? static_cast<float>((model.elevation_max_deg - model.elevation_min_deg) / (model.rings - 1))
                      : 0.0f;
  // Uneven rings (an elevation table): ring k takes the elevations between the midpoints to its neighbours
  // (half a spacing beyond the first and last ring), ring_of_elevation() semantics.
  std::vector<float> bounds;
  if (!model.ring_elevations_deg.empty() && model.rings > 1) {
    const auto& t = model.ring_elevations_deg;
    bounds.push_back(static_cast<float>(t[0] - 0.5 * (t[1] - t[0])));
    for (std::size_t k = 1; k < t.size(); ++k) bounds.push_back(static_cast<float>(0.5 * (t[k - 1] + t[k])));
    bounds.push_back(static_cast<float>(t.back() + 0.5 * (t.back() - t[t.size() - 2])));
  }
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    const float rho2 = p.x() * p.x() + p.y() * p.y();
    const float r2 = rho2 + p.z() * p.z();
    if (!(r2 >= min_r2 && r2 <= max_r2)) continue;  // also drops NaN
    int ring;
    if (use_ring) {
      ring = scan.ring[i];
      if (ring >= model.rings) continue;
    } else if (model.rings == 1) {
      const float el = detail::fast_atan2(p.z(), std::sqrt(rho2)) * kRadToDeg;
      if (std::fabs(el - el_min) > 1.0f) continue;
      ring = 0;
    } else if (!bounds.empty()) {
      const float el = detail::fast_atan2(p.z(), std::sqrt(rho2)) * kRadToDeg;
      if (!(el >= bounds.front() && el <= bounds.back())) continue;
      const auto it = std::upper_bound(bounds.begin() + 1, bounds.end() - 1, el);
      ring = static_cast<int>(it - bounds.begin()) - 1;
    } else {
      const float el = detail::fast_atan2(p.z(), std::sqrt(rho2)) * kRadToDeg;
      const long r = std::lround((el - el_min) / spacing);
      if (r < 0 || r >= model.rings) continue;
      ring = static_cast<int>(r);
    }
    const float az = detail::fast_atan2(p.y(), p.x()) * kRadToDeg;  // (-180, 180]
    int col = static_cast<int>((180.0f - az) * cols_per_deg);
    if (col >= img.cols) col = img.cols - 1;
    if (col < 0) col = 0;
    const int row = model.rings - 1 - ring;
    float& px = img.range[static_cast<std::size_t>(row) * img.cols + col];
    const float range = std::sqrt(r2);
    if (px < 0.0f || range < px) px = range;
  }
  return img;
}

}  // namespace radiomap::reloc
