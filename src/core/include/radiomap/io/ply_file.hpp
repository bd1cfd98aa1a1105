#pragma once
/// @file ply_file.hpp
/// The PLY format itself (no PCL here): a strict reader of a PLY file's vertex element (issue 15). PCL's PLYReader
/// trusts the header: `obj_info num_cols/num_rows` that disagree with the vertex count make it write past its cloud
/// (an assert that aborts the process in Debian's PCL), negative values become huge sizes. parse_ply() accepts:
/// - the header: `ply`, one `format ascii | binary_little_endian | binary_big_endian 1.0`, `comment` and `obj_info`
///   lines (ignored), `element NAME COUNT` (COUNT in [0, 2^32), names unique, at least one property unless COUNT is 0,
///   as PCL writes `element face 0`), `property TYPE NAME` and `property list COUNT_TYPE TYPE NAME` (names unique in
///   their element; TYPE one of char uchar short ushort int uint float double or int8 uint8 int16 uint16 int32 uint32
///   float32 float64, a list's COUNT_TYPE an integer type), then `end_header`; lines end in LF (CR LF accepted), within
///   1 MiB;
/// - the body, every element in header order: binary = each row's scalars and lists (a list's count non-negative
///   and within the file), the file consumed exactly; ascii = one row per line holding exactly its values, each of
///   its type (integers in range, floats as strtod reads them, nan / inf included), nothing but blank lines after.
/// Nothing is allocated before the body is known to hold the rows the header announces (binary: at least one byte
/// per row; ascii: one line per row).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace radiomap::io {

struct PlyVertices {
  struct Property {
    std::string name;
    char type = 'F';         ///< 'F' float, 'I' signed, 'U' unsigned integer
    std::uint32_t size = 4;  ///< bytes
    std::uint32_t offset = 0;
  };
  std::vector<Property> properties;  ///< the vertex element's scalar properties (its lists are skipped)
  std::uint64_t count = 0;           ///< vertices
  std::uint32_t point_step = 0;      ///< bytes per vertex in `data`
  std::vector<std::uint8_t> data;    ///< count x point_step bytes, host (little-endian) byte order
};

/// Reads a PLY file's vertices as described above. Throws InputError naming the file, the header line or element
/// and what is wrong ("x.ply:5: field 'element': ...", "x.ply: element 'vertex' row 40 of 41: truncated file").
PlyVertices parse_ply(std::string_view bytes, const std::string& source);

}  // namespace radiomap::io
