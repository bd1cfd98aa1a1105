#pragma once
/// @file pointcloud2.hpp
/// Decoding the payload of a sensor_msgs/PointCloud2 into a LidarScan, without any ROS type: the message's
/// fields, steps and data are passed as plain values, so this header stays ROS-free (src/rosbag/import.cpp fills
/// it from the deserialised message).
///
/// What is read, by field name (any `point_step` and field offsets, organised (height > 1) or not, byte order as
/// `is_bigendian` says, rows `row_step` apart):
/// - `x`, `y`, `z`: required, FLOAT32 or FLOAT64, count 1;
/// - `intensity`: optional, any numeric type, to float;
/// - `ring`: optional, any integer type (Velodyne: UINT16, Ouster: UINT8 or UINT16);
/// - per-point time, optional: `time` (Velodyne: FLOAT32 seconds after the header stamp), `t` (Ouster: UINT32
///   nanoseconds after the header stamp), `timestamp` (FLOAT64 absolute seconds, e.g. Hesai), turned into seconds
///   relative to the header stamp.
/// Other fields (reflectivity, ambient, range, ...) are ignored. A point with a non-finite coordinate or exactly
/// at the origin (Ouster's "no return" in an organised cloud) is left out and counted; the others keep their
/// memory order (row by row, column by column).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::rosbag {

/// sensor_msgs/PointField datatypes (the numbers of the message definition).
enum class PointFieldType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};

struct PointFieldInfo {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  ///< PointFieldType value; anything else is an error
  std::uint32_t count = 1;
};

/// The geometry of a PointCloud2 message (everything but the header's frame and stamp).
struct CloudLayout {
  std::uint32_t height = 1, width = 0;
  std::vector<PointFieldInfo> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
};

/// Which per-point time field a layout has.
enum class PointTimeField { kNone, kVelodyneTime, kOusterT, kAbsoluteTimestamp };

struct DecodedCloud {
  LidarScan scan;                    ///< points, intensity (when the field exists), ring (when it exists)
  std::vector<double> point_time_s;  ///< [s] after the header stamp, per kept point; empty without a time field
  PointTimeField time_field = PointTimeField::kNone;
  std::size_t points_in_message = 0;  ///< width * height
  std::size_t dropped_invalid = 0;    ///< non-finite or at the origin
  int max_ring = -1;                  ///< largest ring value seen (-1 without a ring field or point)
};

/// Checks the layout (x/y/z present and floating point, every field inside point_step, known datatypes,
/// point_step * width <= row_step, row_step * height == data size) and decodes it. `header_stamp_s` is only used
/// for an absolute `timestamp` field. Throws InputError(`where`, problem) — `where` names bag, topic and message.
DecodedCloud decode_pointcloud2(const CloudLayout& layout, const std::uint8_t* data, std::size_t size,
                                double header_stamp_s, const std::string& where);
/// The same into `out`, whose vectors keep their capacity from one cloud to the next (no allocation per cloud).
void decode_pointcloud2(const CloudLayout& layout, const std::uint8_t* data, std::size_t size, double header_stamp_s,
                        const std::string& where, DecodedCloud& out);

/// Bytes of one element of a PointField datatype (0 for an unknown type).
std::size_t point_field_size(std::uint8_t datatype);

}  // namespace radiomap::rosbag
