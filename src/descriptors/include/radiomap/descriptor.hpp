#pragma once
/// @file descriptor.hpp
/// The LiDAR place-recognition descriptor interface of method.md (A): a range image -> (q, w), both 64-d.
/// q is orientation-invariant (used to query the k-d tree); w is orientation-specific (its circular
/// cross-correlation with another w gives the yaw difference). Implementations live in src/reloc/ and are
/// created by name, so that the store records which extractor (and which parameters) built its descriptors and
/// queries use the same ones.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "radiomap/lidar_model.hpp"
#include "radiomap/types.hpp"

namespace radiomap {

inline constexpr int kDescriptorDim = 64;
using DescriptorVector = Eigen::Matrix<float, kDescriptorDim, 1>;

struct Descriptor {
  DescriptorVector q = DescriptorVector::Zero();  ///< orientation-invariant place code
  DescriptorVector w = DescriptorVector::Zero();  ///< orientation-specific code (yaw regression)
  /// A two-stage extractor's full code, compared by DescriptorExtractor::compare() (Scan Context: its rings x
  /// sectors matrix, ring-major). Empty for the one-stage extractors. Not stored in the map store's descriptors
  /// layer: a store binding recomputes it from the keyframe clouds (eval/store_binding.hpp).
  std::vector<float> code;
};

/// The second stage's verdict on one pair of descriptors (DescriptorExtractor::compare()).
struct DescriptorComparison {
  double distance = 0.0;  ///< smaller = more alike (the extractor's own scale)
  double yaw_rad = 0.0;   ///< T_ref_query's yaw, as yaw_between()
};

/// Spherical projection of a scan: rows = the sensor's rings (row 0 = highest elevation), columns = azimuth bins
/// over the model's FOV, column 0 at azimuth +180 deg going clockwise (decreasing azimuth). Empty pixels are
/// marked by `kEmpty` (never a zero range that would look like an obstacle).
struct RangeImage {
  static constexpr float kEmpty = -1.0f;
  int rows = 0;
  int cols = 0;
  std::vector<float> range;  ///< [m] rows * cols, row-major; kEmpty where no return
  float at(int r, int c) const { return range[static_cast<std::size_t>(r) * cols + c]; }
  bool empty_at(int r, int c) const { return at(r, c) < 0.0f; }
};

/// Extracts (q, w) from a scan. Implementations are immutable after construction and thread-safe to call.
class DescriptorExtractor {
 public:
  virtual ~DescriptorExtractor() = default;
  /// Stable name stored in the map store ("fourier", "scancontext", "onnx", ...).
  virtual std::string name() const = 0;
  /// The extractor's parameters as a JSON object (stored in the manifest; make_extractor() accepts it back).
  virtual std::string params_json() const = 0;
  /// The range image the extractor works on (exposed for the noise test and for rendering).
  virtual RangeImage project(const LidarScan& scan) const = 0;
  /// Descriptor of a range image made by project().
  virtual Descriptor extract(const RangeImage& image) const = 0;
  /// Convenience: extract(project(scan)).
  Descriptor extract(const LidarScan& scan) const { return extract(project(scan)); }
  /// Yaw [rad] that rotates the scan of `reference` onto the scan of `query` (T_ref_query's yaw), from w.
  virtual double yaw_between(const Descriptor& reference, const Descriptor& query) const = 0;
  /// Two-stage retrieval (Scan Context): how many of the k-d tree's nearest keyframes by q are re-ranked by
  /// compare() (0, the default: the tree's order is final).
  virtual std::size_t rerank_candidates() const { return 0; }
  /// The second stage's distance and yaw between two descriptors of this extractor (default: ||q_ref - q_query||
  /// and yaw_between()). Throws UsageError when a two-stage extractor's descriptor lacks its code.
  virtual DescriptorComparison compare(const Descriptor& reference, const Descriptor& query) const {
    return {static_cast<double>((reference.q - query.q).norm()), yaw_between(reference, query)};
  }
  /// compare()'s distance alone, what the re-ranking needs (an extractor whose yaw costs more than its distance, as
  /// fourier's from w, overrides it to skip the yaw).
  virtual double rerank_distance(const Descriptor& reference, const Descriptor& query) const {
    return compare(reference, query).distance;
  }
};

/// Creates an extractor by name for a sensor model; `params_json` may be "" (defaults) or the object returned by
/// params_json(). Throws UsageError for an unknown name or invalid parameters.
std::unique_ptr<DescriptorExtractor> make_extractor(const std::string& name, const LidarModel& model,
                                                    const std::string& params_json = "");
/// Names make_extractor() knows.
std::vector<std::string> extractor_names();

}  // namespace radiomap
