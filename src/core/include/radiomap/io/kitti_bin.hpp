#pragma once
/// @file kitti_bin.hpp
/// KITTI Velodyne scan files: little-endian float32 records (x, y, z, intensity), sensor frame, metres.
#include <string>

#include "radiomap/types.hpp"

namespace radiomap::io {

/// Reads a KITTI .bin. Throws InputError when the size is not a multiple of 16 bytes, a coordinate is not
/// finite, or the file holds no point. `stamp` is left at 0 (times come from a times file or the name).
LidarScan read_kitti_bin(const std::string& path);

/// Writes a KITTI .bin (intensity 0 when the scan has none). Throws IoError.
void write_kitti_bin(const std::string& path, const LidarScan& scan);

}  // namespace radiomap::io
