// check_octomap_file(): OctoMap's .bt layout walked without OctoMap (octomap_file.hpp).
#include "radiomap/maps/octomap_file.hpp"

#include <cmath>
#include <cstdlib>
#include <vector>

#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::maps {

OctomapFileInfo check_octomap_file(const std::string& path) {
  const std::string bytes = io::read_file(path);
  std::size_t pos = 0, line_no = 0;
  auto next_line = [&](std::string& line) {
    if (pos >= bytes.size()) return false;
    const std::size_t nl = bytes.find('\n', pos);
    const std::size_t end = nl == std::string::npos ? bytes.size() : nl;
    line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl == std::string::npos ? bytes.size() : nl + 1;
    ++line_no;
    return true;
  };
  std::string line;
  if (!next_line(line) || line.rfind("# Octomap OcTree binary file", 0) != 0)
    throw InputError(path, 1, "", "not an OctoMap binary tree: the first line must be '# Octomap OcTree binary file'");
  OctomapFileInfo info;
  bool have_id = false, have_size = false, have_res = false, have_data = false;
  std::uint64_t size = 0;
  while (!have_data && next_line(line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto t = io::split_ws(line);
    if (t.empty()) continue;
    if (t[0] == "data" && t.size() == 1) {
      have_data = true;
    } else if (t[0] == "id" && t.size() == 2) {
      if (t[1] != "OcTree") throw InputError(path, line_no, "id", "'" + t[1] + "' is not an OcTree");
      have_id = true;
    } else if (t[0] == "size" && t.size() == 2) {
      if (t[1].empty() || t[1].size() > 18 || t[1].find_first_not_of("0123456789") != std::string::npos)
        throw InputError(path, line_no, "size", "not a node count ('" + t[1].substr(0, 30) + "')");
      size = std::strtoull(t[1].c_str(), nullptr, 10);
      if (size > 0xffffffffull)  // OctoMap reads it as an unsigned int
        throw InputError(path, line_no, "size", "more than 2^32 - 1 nodes");
      have_size = true;
    } else if (t[0] == "res" && t.size() == 2) {
      info.resolution_m = io::parse_double(t[1], path, line_no, "res");
      if (!(info.resolution_m >= 1e-4 && info.resolution_m <= 1e4))
        throw InputError(path, line_no, "res", "resolution outside [1e-4, 1e4] m");
      have_res = true;
    } else {
      throw InputError(path, line_no, "", "unknown header line '" + line.substr(0, 40) + "'");
    }
  }
  if (!have_data) throw InputError(path, "no 'data' line: truncated header");
  // OctoMap refuses a header without its id ("ID not set"; found by the store_octomap fuzz target).
  if (!have_id) throw InputError(path, "no 'id OcTree' line in the header");
  if (!have_size) throw InputError(path, "no 'size' line in the header");
  if (!have_res) throw InputError(path, "no 'res' line in the header");
  // The node stream, depth first (OccupancyOcTreeBase::readBinaryNode's order).
  constexpr int kTreeDepth = 16;
  if (size > 0) {
    std::vector<int> stack{0};  // depths of the inner nodes still to read
    info.nodes = 1;
    while (!stack.empty()) {
      const int depth = stack.back();
      stack.pop_back();
      if (pos + 2 > bytes.size())
        throw InputError(path, "the node data ends after " + std::to_string(info.nodes) + " nodes: truncated file");
      const unsigned codes = static_cast<unsigned char>(bytes[pos]) | (static_cast<unsigned char>(bytes[pos + 1]) << 8);
      pos += 2;
      if (codes == 0) {
        // OcTree::writeBinary marks a child "inner" only when it has children; only the root (a tree pruned to
        // one node) is written without any, and OctoMap then counts it as a leaf.
        if (depth > 0)
          throw InputError(path, "node " + std::to_string(info.nodes) + " is marked as having children but has none");
        ++info.leaves;
        continue;
      }
      std::vector<int> inner;
      for (int i = 0; i < 8; ++i) {
        const unsigned c = (codes >> (2 * i)) & 3u;
        if (c == 0) continue;
        ++info.nodes;
        if (c == 3) {
          if (depth + 1 >= kTreeDepth)
            throw InputError(path, "a node at depth " + std::to_string(depth + 1) +
                                       " claims children: OctoMap trees are " + std::to_string(kTreeDepth) + " deep");
          inner.push_back(depth + 1);
        } else {
          ++info.leaves;
        }
      }
      // Depth first in child order: the first inner child is read next.
      for (auto it = inner.rbegin(); it != inner.rend(); ++it) stack.push_back(*it);
      if (info.nodes > size)
        throw InputError(path, 0, "size", "the data holds more than the header's " + std::to_string(size) + " nodes");
    }
  }
  if (pos != bytes.size())
    throw InputError(path, std::to_string(bytes.size() - pos) + " bytes after the tree's data: trailing garbage");
  if (info.nodes != size)
    throw InputError(path, 0, "size",
                     std::to_string(size) + " nodes announced, the data holds " + std::to_string(info.nodes));
  return info;
}

}  // namespace radiomap::maps
