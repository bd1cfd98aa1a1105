#pragma once
/// @file extractors.hpp
/// The descriptor extractors behind make_extractor() (descriptor.hpp), with their configurations.
///
/// Range image convention (shared by every extractor, see descriptor.hpp): rows = the model's rings, row 0 = the
/// highest elevation; columns = `LidarModel::azimuth_bins` over a full 360 deg revolution (also for a sensor whose
/// FOV is narrower: the columns it cannot see stay empty, so that a yaw is always a circular column shift);
/// column c spans the azimuths (180 - 360 (c+1)/cols, 180 - 360 c/cols] deg (column 0 starts at +180 deg, going
/// clockwise). A pixel keeps the nearest return that falls into it; points outside [min_range, max_range] or
/// outside the elevation FOV (by more than half a ring spacing) are dropped.
///
/// Thread safety: every extractor is immutable after construction; all methods are const and thread-safe.
#include <memory>
#include <string>

#include "radiomap/descriptor.hpp"

namespace radiomap::reloc {

/// Spherical projection of `scan` (sensor frame) to a range image for `model` (convention above). When the scan
/// has per-point rings (scan.ring of the same size as points) they select the row; otherwise the elevation does.
/// Thread-safe; each calling thread keeps one scratch image (rings x (azimuth_bins + 16) floats) between calls.
RangeImage project_to_range_image(const LidarScan& scan, const LidarModel& model);

/// "fourier": the non-learned (q, w) extractor of method.md (A).
/// The range image is pooled into `bands` elevation bands x `sectors` azimuth sectors (by default the max range of
/// the valid pixels; 0 where a cell is empty; defaults chosen on the simulated corridors, docs/evaluation.md). q = for
/// each band, the magnitudes |X_k| / sectors of the discrete Fourier transform along azimuth for k = 0 .. 64/bands - 1
/// (a yaw is a circular shift, which only changes the phases), raised to `magnitude_power`, then the whole q scaled to
/// unit L2 norm. w = the per-column profile (mean log(1 + range) over all rows) pooled to 64 bins of increasing azimuth
/// over 360 deg, 0 where a bin has no return, scaled to unit L2 norm. yaw_between() = yaw_from_masked_profiles(w_ref,
/// w_query).
/// Two-stage retrieval (`candidates` > 0, the default): Descriptor::code = the sector profile, per sector the max
/// cell over the bands raised to `profile_power` (0 = empty), and compare() = P * ||q_ref - q_query|| ^ `q_power`,
/// where P = the minimum over the `sectors` circular shifts of the mean over the sectors seen by either scan of
/// |p_ref - p_query| (empty = 0: a sector one scan saw costs its whole value). The relocalizer re-ranks the k-d
/// tree's first `candidates` by it; its yaw is yaw_between()'s (w), so the verification's heading prior is as before.
struct FourierConfig {
  int bands = 8;                 ///< elevation bands (1, 2, 4, 8, 16, 32 or 64; clamped to the model's rings)
  int sectors = 128;             ///< azimuth sectors for q (>= 2 * 64 / bands, power of two not required)
  double magnitude_power = 1.0;  ///< exponent on |X_k| (0.5 = square root tames the DC term) [-]
  bool max_pool = true;          ///< q cells: the max (default: keeps the far end of a corridor) or the mean
  bool log_range = false;        ///< q cells pool log(1 + range) (true) or the range in metres (false, default)
  int candidates = 80;           ///< two-stage: the k-d tree's first N re-ranked by compare() (0: one stage)
  double profile_power = 2.0;    ///< the second stage's profile: (max range over the bands [m]) ^ this [-]
  double q_power = 0.25;         ///< compare() = profile distance x ||q_ref - q_query|| ^ this (0: the profile only)
};
std::unique_ptr<DescriptorExtractor> make_fourier_extractor(const LidarModel& model, const FourierConfig& cfg = {});

/// "scancontext": Scan Context (Kim & Kim, IROS 2018) with its two-stage search.
/// The scan's points (back-projected pixels of the range image, sensor frame) in a polar grid of `rings` radial
/// rings (up to `max_radius_m`) x `sectors` azimuth sectors in the x-y plane; a cell holds the max height of its
/// points (z + `height_offset_m`, clamped at 0; a 2-D scanner: 1 where the cell has a point), 0 = empty.
/// - Descriptor::code = that matrix (ring-major).
/// - q = the ring key of the paper: per ring, the fraction of its sectors that are occupied (||r_i||_0 / N_s;
///   yaw-invariant), in q[0 .. rings-1], the rest 0. The map's k-d tree retrieves the nearest `candidates` by it.
/// - compare() = the paper's distance D = min over the column shifts n of d(I_q, I_ref shifted by n), where
///   d = 1 - the mean over the sectors occupied in both of the cosine similarity of the two columns (1 when no
///   sector is); its yaw = the best shift (T_ref_query's yaw), refined between shifts by a parabola through the
///   distances at n - 1, n, n + 1. The relocalizer re-ranks the tree's first `candidates` by D.
/// - w = the sector key (per 64-bin azimuth sector, the mean cell over the rings), unit-normalised, for
///   yaw_between() when a descriptor has no code; with codes yaw_between() = compare()'s yaw.
struct ScanContextConfig {
  int rings = 20;                ///< radial rings [-] (the paper's 20)
  int sectors = 60;              ///< azimuth sectors [-] (the paper's 60: 6 deg)
  double max_radius_m = 40.0;    ///< [m] outer radius of the polar grid (the paper's 80 m for an HDL-64E outdoors)
  double height_offset_m = 2.0;  ///< [m] added to z so that ground returns are > 0
  int candidates = 10;           ///< [-] the ring-key tree's nearest re-ranked by the column-shift distance (paper: 10)
};
std::unique_ptr<DescriptorExtractor> make_scancontext_extractor(const LidarModel& model,
                                                                const ScanContextConfig& cfg = {});

/// "histogram": the plain baseline: q = the histogram of ranges (64 bins over [0, max_range_m], unit norm); w as
/// "fourier". Parameter: max_range_m (default: the model's).

/// "onnx": a learned extractor read from an ONNX file through OpenCV's dnn module (cv::dnn::readNetFromONNX).
/// Input: the range image as a 1 x 1 x rows x cols float tensor (range / model.max_range_m, empty = 0).
/// Output: one tensor of 128 floats, q = the first 64, w = the last 64 (both unit-normalised here; w zero-mean).
/// yaw_between() = yaw_from_profiles() (w read as a 64-bin azimuth profile, no empty-bin mask).
/// The network is run under a mutex (cv::dnn::Net is not re-entrant); throws UsageError when the file cannot be
/// read or the output does not hold 128 values.
struct OnnxConfig {
  std::string model_path;  ///< path of the .onnx file
};
std::unique_ptr<DescriptorExtractor> make_onnx_extractor(const LidarModel& model, const OnnxConfig& cfg);

/// Yaw [rad] that best aligns two 64-bin azimuth profiles: the psi maximising sum_a w_ref(a + psi) w_query(a),
/// i.e. T_ref_query's yaw when w_query was taken by a sensor rotated by psi. Bins index increasing azimuth over
/// 360 deg. Sub-bin accuracy through trigonometric interpolation of the correlation. Result in (-pi, pi].
double yaw_from_profiles(const DescriptorVector& w_ref, const DescriptorVector& w_query);

/// The same for profiles whose non-positive bins mean "no data" (a sensor with a narrow FOV, empty sectors): the
/// normalised cross-correlation over the bins valid in both, maximised over integer shifts and refined on a
/// 0.02-bin grid (w_ref linearly interpolated). Shifts are only considered when the valid bins overlap in at least
/// max(6, half the valid bins of the sparser profile); returns 0 when none does.
double yaw_from_masked_profiles(const DescriptorVector& w_ref, const DescriptorVector& w_query);

}  // namespace radiomap::reloc
