// PCD / PLY through PCL. The only file of radiomap_cloud_io, and the only place the readers include PCL.
#include "radiomap/io/cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>

#include "radiomap/error.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/pcd_file.hpp"
#include "radiomap/io/ply_file.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {
namespace {

void quiet_pcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

double read_value(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::INT64: {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      return static_cast<double>(v);
    }
    case pcl::PCLPointField::UINT64: {
      std::uint64_t v;
      std::memcpy(&v, p, 8);
      return static_cast<double>(v);
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::nan("");
  }
}

/// A field of a cloud's points: where it lies in a point and its PCL datatype.
struct Field {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
};

const Field* find_field(const std::vector<Field>& fields, const std::string& name) {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// The scan in `n` points of `point_step` bytes at `data` (the caller checked that they are there).
LidarScan from_body(const std::vector<Field>& fields, const std::uint8_t* data, std::size_t n, std::uint64_t point_step,
                    const std::string& path, const CloudReadOptions& options, CloudReadStats* stats) {
  const Field* fx = find_field(fields, "x");
  const Field* fy = find_field(fields, "y");
  const Field* fz = find_field(fields, "z");
  if (!fx || !fy || !fz) throw InputError(path, "field 'x', 'y' or 'z' missing from the cloud");
  const Field* fi = find_field(fields, "intensity");
  const Field* fr = find_field(fields, "ring");
  for (const Field* f : {fx, fy, fz, fi, fr})
    if (f && static_cast<std::uint64_t>(f->offset) + pcl::getFieldSize(f->datatype) > point_step)
      throw InputError(path, 0, f->name, "lies outside the point (offset " + std::to_string(f->offset) + ")");
  if ((fx->datatype != pcl::PCLPointField::FLOAT32 && fx->datatype != pcl::PCLPointField::FLOAT64) ||
      (fy->datatype != pcl::PCLPointField::FLOAT32 && fy->datatype != pcl::PCLPointField::FLOAT64) ||
      (fz->datatype != pcl::PCLPointField::FLOAT32 && fz->datatype != pcl::PCLPointField::FLOAT64))
    throw InputError(path, 0, "x y z", "must be float32 or float64 (TYPE F, SIZE 4 or 8)");
  LidarScan scan;
  scan.points.reserve(n);
  if (fi) scan.intensity.reserve(n);
  if (fr) scan.ring.reserve(n);
  std::size_t dropped = 0;
  // float32 x y z (every scan radiomap writes): read as floats; anything else through read_value (the same values:
  // a float converts to double and back exactly).
  const bool xyz_f32 = fx->datatype == pcl::PCLPointField::FLOAT32 && fy->datatype == pcl::PCLPointField::FLOAT32 &&
                       fz->datatype == pcl::PCLPointField::FLOAT32;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + i * point_step;
    double x, y, z;
    if (xyz_f32) {
      float v[3];
      std::memcpy(&v[0], p + fx->offset, 4);
      std::memcpy(&v[1], p + fy->offset, 4);
      std::memcpy(&v[2], p + fz->offset, 4);
      x = v[0];
      y = v[1];
      z = v[2];
    } else {
      x = read_value(p + fx->offset, fx->datatype);
      y = read_value(p + fy->offset, fy->datatype);
      z = read_value(p + fz->offset, fz->datatype);
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++dropped;
      continue;
    }
    scan.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    if (fi) scan.intensity.push_back(static_cast<float>(read_value(p + fi->offset, fi->datatype)));
    if (fr) {
      const double r = read_value(p + fr->offset, fr->datatype);
      scan.ring.push_back(static_cast<std::uint16_t>(r >= 0 && r < 65536 ? r : 0));
    }
  }
  if (stats) {
    stats->points_in_file = n;
    stats->dropped_nonfinite = dropped;
  }
  if (scan.points.empty() && !options.allow_empty)
    throw InputError(path,
                     n == 0 ? "empty scan (no point)" : "empty scan (no finite point among " + std::to_string(n) + ")");
  return scan;
}

LidarScan from_cloud2(const pcl::PCLPointCloud2& c, const std::string& path, const CloudReadOptions& options,
                      CloudReadStats* stats) {
  std::vector<Field> fields;
  for (const auto& f : c.fields) fields.push_back({f.name, f.offset, f.datatype});
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  if (c.data.size() < n * c.point_step)
    throw InputError(path, "data holds " + std::to_string(c.data.size()) + " bytes, header announces " +
                               std::to_string(n * c.point_step) + ": truncated file");
  return from_body(fields, c.data.data(), n, c.point_step, path, options, stats);
}

/// The fields of a checked PCD header as PCL lays them out (each after the previous, SIZE x COUNT bytes).
std::vector<Field> fields_of(const PcdLayout& L) {
  std::vector<Field> out;
  std::uint32_t offset = 0;
  for (std::size_t i = 0; i < L.fields.size(); ++i) {
    const char t = L.types[i];
    const std::uint32_t z = L.sizes[i];
    std::uint8_t dt = 0;
    if (t == 'F') dt = z == 4 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::FLOAT64;
    if (t == 'I')
      dt = z == 1   ? pcl::PCLPointField::INT8
           : z == 2 ? pcl::PCLPointField::INT16
           : z == 4 ? pcl::PCLPointField::INT32
                    : pcl::PCLPointField::INT64;
    if (t == 'U')
      dt = z == 1   ? pcl::PCLPointField::UINT8
           : z == 2 ? pcl::PCLPointField::UINT16
           : z == 4 ? pcl::PCLPointField::UINT32
                    : pcl::PCLPointField::UINT64;
    out.push_back({L.fields[i], offset, dt});
    offset += z * L.counts[i];
  }
  return out;
}

}  // namespace

LidarScan read_pcd(const std::string& path, const CloudReadOptions& options, CloudReadStats* stats) {
  quiet_pcl();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(
        path, std::filesystem::is_directory(path, ec) ? "is a directory, not a PCD file" : "cannot open for reading");
  // Our strict check first: the header against the file's size and body, before PCL allocates what it announces.
  // A binary body is read here from the same bytes (PCL's readBodyBinary copies them as they are); PCL still reads
  // the header (it must read it as the check did) and reads the ASCII and compressed bodies.
  const std::string bytes = read_file(path);
  const PcdLayout layout = check_pcd_bytes(bytes, path);
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  int header_rc = 0;
  try {  // PCL 1.13's header parser throws std::out_of_range on some headers (found by the pcd fuzz target)
    header_rc = reader.readHeader(path, header, origin, orientation, version, data_type, data_idx);
  } catch (const std::bad_alloc&) {
    throw IoError(path + ": out of memory reading the PCD header");
  } catch (const std::exception& e) {
    throw InputError(path, std::string("not a PCD file PCL can read (its header parser failed: ") + e.what() + ")");
  }
  if (header_rc < 0) throw InputError(path, "not a PCD file (unreadable header)");
  // PCL must read the header as the check did, or the check's bounds say nothing about what PCL allocates.
  const std::uint64_t pcl_points = static_cast<std::uint64_t>(header.width) * header.height;
  if (pcl_points != layout.points || header.point_step != layout.point_step ||
      (data_type != 0 && data_idx != layout.data_offset))
    throw InputError(path, "PCL reads this header as " + std::to_string(pcl_points) + " points of " +
                               std::to_string(header.point_step) + " bytes, not as written (" +
                               std::to_string(layout.points) + " of " + std::to_string(layout.point_step) + ")");
  if (layout.data == PcdLayout::Data::kBinary)
    return from_body(fields_of(layout), reinterpret_cast<const std::uint8_t*>(bytes.data()) + layout.data_offset,
                     static_cast<std::size_t>(layout.points), layout.point_step, path, options, stats);
  pcl::PCLPointCloud2 cloud;
  if (pcl_points == 0) {
    cloud = header;  // PCL's reader crashes on a binary body of 0 points: do not call it
  } else {
    int rc = 0;
    try {
      rc = reader.read(path, cloud, origin, orientation, version);
    } catch (const std::bad_alloc&) {
      throw IoError(path + ": out of memory reading " + std::to_string(layout.points) + " points (" +
                    std::to_string(layout.points * layout.point_step) + " bytes)");
    } catch (const std::exception& e) {
      throw InputError(path, std::string("malformed PCD (PCL's reader failed: ") + e.what() + ")");
    }
    if (rc < 0) throw InputError(path, "malformed or truncated PCD (PCL could not read the data)");
  }
  return from_cloud2(cloud, path, options, stats);
}

LidarScan read_ply(const std::string& path, const CloudReadOptions& options, CloudReadStats* stats) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(
        path, std::filesystem::is_directory(path, ec) ? "is a directory, not a PLY file" : "cannot open for reading");
  // Our own strict reader (ply_file.hpp): PCL's PLYReader trusts the header and aborts the process on some lies.
  PlyVertices v = parse_ply(read_file(path), path);
  pcl::PCLPointCloud2 cloud;
  cloud.width = static_cast<std::uint32_t>(v.count);
  cloud.height = 1;
  cloud.point_step = v.point_step;
  cloud.row_step = static_cast<std::uint32_t>(std::min<std::uint64_t>(v.count * v.point_step, 0xffffffffu));
  cloud.is_dense = false;
  for (const auto& p : v.properties) {
    pcl::PCLPointField f;
    f.name = p.name;
    f.offset = p.offset;
    f.count = 1;
    if (p.type == 'F') f.datatype = p.size == 4 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::FLOAT64;
    if (p.type == 'I')
      f.datatype = p.size == 1   ? pcl::PCLPointField::INT8
                   : p.size == 2 ? pcl::PCLPointField::INT16
                                 : pcl::PCLPointField::INT32;
    if (p.type == 'U')
      f.datatype = p.size == 1   ? pcl::PCLPointField::UINT8
                   : p.size == 2 ? pcl::PCLPointField::UINT16
                                 : pcl::PCLPointField::UINT32;
    cloud.fields.push_back(f);
  }
  cloud.data = std::move(v.data);
  return from_cloud2(cloud, path, options, stats);
}

LidarScan read_scan(const std::string& path, const CloudReadOptions& options, CloudReadStats* stats) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".pcd") return read_pcd(path, options, stats);
  if (ext == ".ply") return read_ply(path, options, stats);
  if (ext == ".bin") {
    if (options.allow_empty) {
      std::error_code ec;
      if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) == 0) return {};
    }
    LidarScan s = read_kitti_bin(path);
    if (stats) stats->points_in_file = s.points.size();
    return s;
  }
  throw InputError(path, "unknown scan file extension '" + ext + "' (expected .pcd, .ply or .bin)");
}

}  // namespace radiomap::io
