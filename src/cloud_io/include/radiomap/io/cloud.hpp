#pragma once
/// @file cloud.hpp
/// Reading point-cloud files through PCL: PCD (ascii, binary, binary_compressed) and PLY, plus dispatch to the
/// KITTI .bin reader (the writers are PCL-free, in core: radiomap/io/cloud_write.hpp, included here). Lives in the
/// small target `radiomap_cloud_io` (alias radiomap::cloud_io) so that radiomap_core does not link PCL; no PCL type
/// appears in this header.
///
/// Reading: fields x, y, z (float32 or float64) are required; `intensity` (any numeric type) and `ring`
/// (any integer type) are taken when present. Points with a non-finite coordinate (the NaN "no return" of an
/// organised cloud) are dropped and counted. Thread-safe (no shared state).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "radiomap/io/cloud_write.hpp"  // the writers (write_pcd_binary, write_ply_binary) live in core
#include "radiomap/types.hpp"

namespace radiomap::io {

struct CloudReadOptions {
  bool allow_empty = false;  ///< when false, a cloud with no finite point throws InputError("empty scan")
};

struct CloudReadStats {
  std::size_t points_in_file = 0;  ///< width * height
  std::size_t dropped_nonfinite = 0;
};

/// Reads a PCD. Throws InputError naming the file on an unreadable header, a body shorter than the header
/// announces (truncated file), missing x/y/z fields, or (unless allowed) no finite point.
LidarScan read_pcd(const std::string& path, const CloudReadOptions& options = {}, CloudReadStats* stats = nullptr);
/// Reads a PLY's vertex element (ascii, binary little / big endian) with radiomap's own strict reader
/// (io/ply_file.hpp), not PCL's PLYReader, which aborts the process on some malformed headers. Same errors as read_pcd.
LidarScan read_ply(const std::string& path, const CloudReadOptions& options = {}, CloudReadStats* stats = nullptr);
/// By extension: .pcd, .ply, .bin (KITTI). Throws InputError for another extension. stamp is left at 0.
LidarScan read_scan(const std::string& path, const CloudReadOptions& options = {}, CloudReadStats* stats = nullptr);

}  // namespace radiomap::io
