#pragma once
/// @file cloud_write.hpp
/// The one writer of point-cloud files (PCL-free): binary PCD (keyframes, the map cloud, simulated scans) and
/// binary PLY. Readers are in radiomap_cloud_io (io/cloud.hpp, through PCL).
///
/// A binary PCD is written in exactly the layout PCL 1.13's `pcl::PCDWriter::writeBinary` produces on a machine
/// with 4 KiB pages (what radiomap wrote through PCL before, so stores and surveys keep their bytes): the v0.7
/// header (VIEWPOINT 0 0 0 1 0 0 0, HEIGHT 1, unorganised), `DATA binary`, the packed little-endian points, then
/// zero bytes up to 4096 + the data's size. Here the page is always 4096 bytes: same scan, same bytes, on any
/// machine. PCL, CloudCompare and Open3D read these files.
///
/// An empty scan is written as a valid file with POINTS 0 (header and the zero fill, as PCL writes it), not
/// refused and not written header-only: a folder of scans stays readable even where the sensor saw nothing, and
/// the readers (io::read_pcd) decide whether an empty scan is acceptable (CloudReadOptions::allow_empty).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::io {

/// The fields written besides x y z (float32).
struct PcdFields {
  bool intensity = false;  ///< float32 "intensity" (0 for a point the scan has no intensity for)
  bool ring = false;       ///< uint16 "ring" (0 for a point the scan has no ring for)
};

/// The bytes of that binary PCD in `out` (resized; its memory is reused from call to call). Where many scans are
/// written (`import bag`), a caller builds them on its own threads and writes them with io::write_file.
void pcd_binary_bytes(const LidarScan& scan, PcdFields fields, std::string& out);

/// The fields a scan carries: intensity (ring) when it has one per point and at least one point.
PcdFields pcd_fields_of(const LidarScan& scan);

/// Writes a binary PCD with fields x y z, then intensity and ring when asked. Byte-identical for the same scan
/// and fields. Throws IoError naming the file.
void write_pcd_binary(const std::string& path, const LidarScan& scan, PcdFields fields);
/// As above, with the fields the scan carries: intensity (ring) when the scan has one per point and at least
/// one point.
void write_pcd_binary(const std::string& path, const LidarScan& scan);
/// Writes an x y z binary PCD.
void write_pcd_binary(const std::string& path, const std::vector<Eigen::Vector3f>& points);
/// Writes a binary little-endian PLY with float x y z vertices. Throws IoError naming the file.
void write_ply_binary(const std::string& path, const std::vector<Eigen::Vector3f>& points);

}  // namespace radiomap::io
