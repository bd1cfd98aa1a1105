// PointCloud2 payload -> LidarScan (pointcloud2.hpp). No ROS header here: the layout comes as plain values.
#include "radiomap/rosbag/pointcloud2.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "radiomap/error.hpp"

namespace radiomap::rosbag {
namespace {

const char* type_name(std::uint8_t t) {
  switch (t) {
    case 1:
      return "INT8";
    case 2:
      return "UINT8";
    case 3:
      return "INT16";
    case 4:
      return "UINT16";
    case 5:
      return "INT32";
    case 6:
      return "UINT32";
    case 7:
      return "FLOAT32";
    case 8:
      return "FLOAT64";
    default:
      return "unknown";
  }
}

/// Reads one value of `datatype` at p, byte-swapped when `swap`, as a double.
template <typename T>
T load(const std::uint8_t* p, bool swap) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

double load_as_double(const std::uint8_t* p, std::uint8_t datatype, bool swap) {
  switch (datatype) {
    case 1:
      return load<std::int8_t>(p, false);
    case 2:
      return load<std::uint8_t>(p, false);
    case 3:
      return load<std::int16_t>(p, swap);
    case 4:
      return load<std::uint16_t>(p, swap);
    case 5:
      return load<std::int32_t>(p, swap);
    case 6:
      return load<std::uint32_t>(p, swap);
    case 7:
      return load<float>(p, swap);
    case 8:
      return load<double>(p, swap);
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

bool is_integer_type(std::uint8_t t) { return t >= 1 && t <= 6; }

}  // namespace

std::size_t point_field_size(std::uint8_t datatype) {
  switch (datatype) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
      return 8;
    default:
      return 0;
  }
}

DecodedCloud decode_pointcloud2(const CloudLayout& layout, const std::uint8_t* data, std::size_t size,
                                double header_stamp_s, const std::string& where) {
  DecodedCloud out;
  decode_pointcloud2(layout, data, size, header_stamp_s, where, out);
  return out;
}

void decode_pointcloud2(const CloudLayout& layout, const std::uint8_t* data, std::size_t size, double header_stamp_s,
                        const std::string& where, DecodedCloud& out) {
  const PointFieldInfo* fx = nullptr;
  const PointFieldInfo* fy = nullptr;
  const PointFieldInfo* fz = nullptr;
  const PointFieldInfo* fi = nullptr;
  const PointFieldInfo* fr = nullptr;
  const PointFieldInfo* ft = nullptr;
  out.scan.points.clear();
  out.scan.intensity.clear();
  out.scan.ring.clear();
  out.point_time_s.clear();
  out.time_field = PointTimeField::kNone;
  out.dropped_invalid = 0;
  out.max_ring = -1;
  for (const auto& f : layout.fields) {
    const std::size_t es = point_field_size(f.datatype);
    if (es == 0)
      throw InputError(where, 0, "fields." + f.name, "unknown PointField datatype " + std::to_string(f.datatype));
    if (f.count < 1) continue;  // a zero-count field carries nothing (some drivers publish padding this way)
    if (static_cast<std::uint64_t>(f.offset) + es * f.count > layout.point_step)
      throw InputError(where, 0, "fields." + f.name,
                       "offset " + std::to_string(f.offset) + " + " + std::to_string(es * f.count) +
                           " bytes runs past point_step " + std::to_string(layout.point_step));
    if (f.name == "x") fx = &f;
    if (f.name == "y") fy = &f;
    if (f.name == "z") fz = &f;
    if (f.name == "intensity") fi = &f;
    if (f.name == "ring") fr = &f;
    if (f.name == "time") {
      ft = &f;
      out.time_field = PointTimeField::kVelodyneTime;
    } else if (f.name == "t" && !ft) {
      ft = &f;
      out.time_field = PointTimeField::kOusterT;
    } else if (f.name == "timestamp" && !ft) {
      ft = &f;
      out.time_field = PointTimeField::kAbsoluteTimestamp;
    }
  }
  for (const auto* f : {&fx, &fy, &fz}) {
    if (!*f) throw InputError(where, 0, "fields", "the cloud has no x, y and z fields (a point cloud needs all three)");
    if ((*f)->datatype != 7 && (*f)->datatype != 8)
      throw InputError(where, 0, "fields." + (*f)->name,
                       std::string("datatype ") + type_name((*f)->datatype) + ": expected FLOAT32 or FLOAT64");
  }
  if (fr && !is_integer_type(fr->datatype))
    throw InputError(where, 0, "fields.ring",
                     std::string("datatype ") + type_name(fr->datatype) + ": expected an integer type");
  const std::uint64_t w = layout.width, h = layout.height;
  if (static_cast<std::uint64_t>(layout.point_step) * w > layout.row_step)
    throw InputError(where, 0, "row_step",
                     std::to_string(layout.row_step) + " is less than point_step x width (" +
                         std::to_string(static_cast<std::uint64_t>(layout.point_step) * w) + ")");
  if (static_cast<std::uint64_t>(layout.row_step) * h != size)
    throw InputError(where, 0, "data",
                     std::to_string(size) + " bytes for row_step x height = " +
                         std::to_string(static_cast<std::uint64_t>(layout.row_step) * h));
  const std::size_t n = static_cast<std::size_t>(w * h);
  out.points_in_message = n;
  LidarScan& s = out.scan;
  s.points.reserve(n);
  if (fi) s.intensity.reserve(n);
  if (fr) s.ring.reserve(n);
  if (ft) out.point_time_s.reserve(n);
  const bool swap = layout.is_bigendian;
  // Fast path for the common case: float32 x y z in host order.
  const bool xyz_f32 = fx->datatype == 7 && fy->datatype == 7 && fz->datatype == 7 && !swap;
  const bool i_f32 = fi && fi->datatype == 7 && !swap;
  const bool r_u16 = fr && fr->datatype == 4 && !swap, r_u8 = fr && fr->datatype == 2;
  for (std::uint64_t row = 0; row < h; ++row) {
    const std::uint8_t* rp = data + row * layout.row_step;
    for (std::uint64_t col = 0; col < w; ++col) {
      const std::uint8_t* p = rp + col * layout.point_step;
      float x, y, z;
      if (xyz_f32) {
        std::memcpy(&x, p + fx->offset, 4);
        std::memcpy(&y, p + fy->offset, 4);
        std::memcpy(&z, p + fz->offset, 4);
      } else {
        x = static_cast<float>(load_as_double(p + fx->offset, fx->datatype, swap));
        y = static_cast<float>(load_as_double(p + fy->offset, fy->datatype, swap));
        z = static_cast<float>(load_as_double(p + fz->offset, fz->datatype, swap));
      }
      if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) || (x == 0.0f && y == 0.0f && z == 0.0f)) {
        ++out.dropped_invalid;
        continue;
      }
      s.points.emplace_back(x, y, z);
      if (fi) {
        float in;
        if (i_f32)
          std::memcpy(&in, p + fi->offset, 4);
        else
          in = static_cast<float>(load_as_double(p + fi->offset, fi->datatype, swap));
        s.intensity.push_back(in);
      }
      if (fr) {
        std::uint16_t r16 = 0;
        if (r_u16) std::memcpy(&r16, p + fr->offset, 2);
        const double r = r_u16 ? r16 : r_u8 ? p[fr->offset] : load_as_double(p + fr->offset, fr->datatype, swap);
        if (r < 0 || r > 65535)
          throw InputError(where, 0, "ring", "value " + std::to_string(static_cast<long long>(r)) + " out of range");
        const auto ring = static_cast<std::uint16_t>(r);
        s.ring.push_back(ring);
        if (static_cast<int>(ring) > out.max_ring) out.max_ring = ring;
      }
      if (ft) {
        const double v = load_as_double(p + ft->offset, ft->datatype, swap);
        double t = v;
        if (out.time_field == PointTimeField::kOusterT) t = v * 1e-9;
        if (out.time_field == PointTimeField::kAbsoluteTimestamp) t = v - header_stamp_s;
        out.point_time_s.push_back(t);
      }
    }
  }
}

}  // namespace radiomap::rosbag
