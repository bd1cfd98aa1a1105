#pragma once
/// @file scan_dir.hpp
/// A directory of LiDAR scan files (one sweep per file: .pcd, .ply or KITTI .bin) and their timestamps.
///
/// Files are taken in lexicographic order of their names. Their stamps come from, in this order:
/// 1. `times_path` when given;
/// 2. `DIR/times.txt` (the simulator's layout);
/// 3. `DIR/../times.txt` (the KITTI odometry layout: sequences/NN/velodyne + sequences/NN/times.txt);
/// 4. the file names: the name without its extension parsed as a number, seconds, or nanoseconds when it is an
///    integer of 16 digits or more (ROS bag exports such as 1574229541461000000.pcd).
/// A times file must have exactly one stamp per scan file, strictly increasing; with `skip_non_monotonic` a file
/// whose stamp is not after the previous kept one is left out and counted instead.
#include <string>
#include <vector>

namespace radiomap::io {

struct ScanFile {
  std::string path;    ///< path of the scan file
  double stamp = 0.0;  ///< [s]
};

struct ScanDirectory {
  std::vector<ScanFile> files;            ///< in name order, stamps strictly increasing
  std::string times_source;               ///< the times file used, or "file names"
  std::size_t non_monotonic_skipped = 0;  ///< files left out (skip_non_monotonic only)
};

/// Lists DIR's scan files with their stamps. Throws InputError when DIR is not a directory, holds no scan file,
/// the times file's count differs from the file count, or a name does not parse (source 4).
ScanDirectory list_scans(const std::string& dir, const std::string& times_path = "", bool skip_non_monotonic = false);

/// True for the extensions list_scans() takes: .pcd, .ply, .bin (case-sensitive).
bool is_scan_file_name(const std::string& name);

}  // namespace radiomap::io
