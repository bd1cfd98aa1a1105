#pragma once
/// @file kitti_poses.hpp
/// KITTI odometry trajectories: `poses.txt` holds one pose per line as the 12 numbers of the row-major 3x4
/// matrix [R | t] (T_map_robot; metres), `times.txt` one stamp per line [s], same count and order.
/// Lines starting with '#' and blank lines are skipped in both files.
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::io {

/// Reads a times file: one finite stamp [s] per line, strictly increasing. Throws InputError (file, line,
/// field 'stamp') on a malformed or non-increasing stamp, or a file with no stamp.
std::vector<double> read_times(const std::string& path);
/// Writes one stamp per line with 9 decimals. Throws IoError.
void write_times(const std::string& path, const std::vector<double>& stamps);

/// Like read_times() but without the order check (stamps must still be finite): for callers that skip
/// non-monotonic records themselves.
std::vector<double> read_times_unordered(const std::string& path);

/// Reads KITTI 3x4 poses with their times. Throws InputError naming file, line and field on a wrong field
/// count, a non-finite number (NaN included), a rotation that is not orthonormal within 1e-3 or has det < 0
/// (it is re-orthonormalised when within), or a pose count that differs from the stamp count. A stamp not after the
/// previous kept one is an error (times file, line, field 'stamp') unless `skip_non_monotonic`: then that pose is
/// dropped and counted in `*skipped` (the real Intel log has one such stamp).
Trajectory read_kitti_poses(const std::string& poses_path, const std::string& times_path,
                            bool skip_non_monotonic = false, std::size_t* skipped = nullptr);
/// Writes the poses (rows of [R | t], 9 significant decimals). Stamps are not written (see write_times).
void write_kitti_poses(const std::string& path, const Trajectory& trajectory);

}  // namespace radiomap::io
