#pragma once
/// @file pcd_file.hpp
/// The PCD file format itself (no PCL here): a strict check of a file's header against its size and body before
/// any reader allocates what the header announces. (The one PCD writer is io/cloud_write.hpp.)
///
/// PCD v0.7 (pointclouds.org "The PCD file format"): header lines VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT,
/// VIEWPOINT, POINTS, then DATA ascii | binary | binary_compressed and the body. check_pcd_file() accepts a header
/// when:
/// - FIELDS, SIZE, TYPE (and COUNT when given) list the same number of fields; SIZE/TYPE is one of F 4, F 8,
///   I 1/2/4/8, U 1/2/4/8; COUNT >= 1; the point step (sum of SIZE x COUNT) is at most kMaxPointStep;
/// - WIDTH, HEIGHT, POINTS are integers in [0, 2^32) (HEIGHT >= 1, default 1) and POINTS = WIDTH x HEIGHT;
/// - VIEWPOINT (default 0 0 0 1 0 0 0) is 7 finite numbers; VERSION, when given, is 0.7, .7, 0.6, .6, 0.5 or .5;
/// - every key appears once, nothing else but '#' comments precedes DATA, and the header ends within 1 MiB;
/// and its body when:
/// - binary: the file holds exactly POINTS x point step bytes after the header, or that plus the zero padding PCL
///   1.13's writer leaves (the header rounded up to a page of 4, 16 or 64 KiB, then the data): anything shorter is a
///   truncation, anything else trailing garbage;
/// - binary_compressed: the two 32-bit sizes (compressed, uncompressed) fit the file, uncompressed = POINTS x point
///   step, the ratio is one LZF can reach (<= 100), and what follows is nothing or PCL's zero padding to a page;
/// - ascii: exactly POINTS data lines (blank lines and '#' comments aside), each with sum(COUNT) numbers that parse
///   for their TYPE (integers in range; F accepts nan / inf as PCL writes them).
/// So a reader that calls it first never allocates more than the file's size (binary) or 100 x its size
/// (compressed) or 4 x its size (ascii: every value takes at least two characters and becomes at most 8 bytes).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace radiomap::io {

inline constexpr std::uint64_t kMaxPointStep = 1u << 16;  ///< [bytes] per point (a 16-KiB-float descriptor fits)

struct PcdLayout {
  enum class Data { kAscii, kBinary, kBinaryCompressed };
  Data data = Data::kBinary;
  std::vector<std::string> fields;
  std::vector<std::uint32_t> sizes;   ///< bytes per value
  std::vector<char> types;            ///< 'F', 'I', 'U'
  std::vector<std::uint32_t> counts;  ///< values per field
  std::uint64_t width = 0, height = 1, points = 0;
  std::uint64_t point_step = 0;   ///< [bytes] sum of sizes x counts
  std::uint64_t data_offset = 0;  ///< [bytes] where the body starts (after the DATA line)
  std::uint64_t file_bytes = 0;
};

/// Checks a PCD file as described above. Throws InputError naming the file, the header line or field and what is
/// wrong ("x.pcd:7: field 'POINTS': ...", "x.pcd: file is 4100 bytes, the header announces 8192: truncated").
PcdLayout check_pcd_file(const std::string& path);
/// The same over bytes in memory (the whole file); `source` names it in errors.
PcdLayout check_pcd_bytes(std::string_view bytes, const std::string& source);

}  // namespace radiomap::io
