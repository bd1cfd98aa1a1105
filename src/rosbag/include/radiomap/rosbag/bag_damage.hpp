#pragma once
/// @file bag_damage.hpp
/// Where a ROS 1 bag that rosbag_storage cannot open is broken, and what it still holds.
///
/// rosbag_storage locates messages only through the index a closed bag carries at its end (the bag header's
/// `index_pos`, then connection and chunk-info records). A recording that was killed has no index (index_pos 0),
/// and a bag cut short (a copy that stopped, a full disk) has lost it; rosbag_storage then refuses the whole bag
/// and its C++ API has no reindex. So that `radiomap import bag` can still say which topic and which message the
/// damage reaches, this walks the bag's records from the start, as the bag format 2.0 lays them out
/// (http://wiki.ros.org/Bags/Format/2.0): every record is `header_len, header (name=value fields), data_len, data`;
/// chunk records hold connection and message records, raw or compressed (bz2 through libbz2, lz4 through
/// roslz4, the codecs rosbag_storage itself uses).
///
/// This is a diagnosis, not a reader: messages are counted, never decoded, and nothing is imported from a bag
/// without an index. It never throws on a damaged file (that is what it describes); an unreadable file is
/// reported in `problem`.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace radiomap::rosbag {

/// One topic of the readable part: its name, message type and how many complete messages it holds.
struct BagTopicCount {
  std::string topic;
  std::string type;  ///< from the connection header ("" when the header was cut)
  /// Messages `rosbag reindex` recovers: those of the chunks that read whole together with the index records
  /// that follow them (the rule of python3-rosbag's reindex, which drops a chunk whose trailing records are cut).
  std::size_t messages = 0;
  /// Complete message records after those: in the chunk the file ends inside (when uncompressed) or in a whole
  /// chunk whose trailing index records are cut. Readable, but lost to a reindex.
  std::size_t messages_lost_to_reindex = 0;
};

/// What the walk found.
struct BagDamage {
  std::uint64_t file_size = 0;         ///< bytes
  bool version2 = false;               ///< starts with "#ROSBAG V2.0"
  std::uint64_t index_pos = 0;         ///< the bag header's index_pos (0: never indexed)
  bool index_missing = false;          ///< index_pos is 0, lies beyond the end, or the index there is incomplete
  std::uint32_t chunk_count = 0;       ///< the bag header's chunk_count (chunk-info records of the index)
  std::uint32_t connection_count = 0;  ///< the bag header's conn_count
  std::size_t index_chunk_infos = 0;   ///< chunk-info records found at or after index_pos
  std::size_t index_connections = 0;   ///< connection records found at or after index_pos
  bool truncated = false;              ///< a record runs past the end of the file
  std::uint64_t cut_at = 0;            ///< offset of the record the file ends inside (when truncated)
  std::string cut_record;              ///< "chunk 12 (lz4)", "the bag header", ... (when truncated)
  std::size_t complete_chunks = 0;     ///< chunks whose data is whole
  std::size_t recovered_chunks = 0;    ///< chunks a reindex keeps (see BagTopicCount::messages)
  std::vector<BagTopicCount> topics;   ///< in the order their first connection appears
  /// The first message that cannot be read, "topic '/t' message N" (N = its 0-based index on the topic, counting
  /// every message before it, those of the cut chunk included), when
  /// the record that is cut shows it (an uncompressed chunk cut inside a message); else "".
  std::string first_lost;
  /// The topic and index of the last complete message, "topic '/t' message N"; "" when there is none.
  std::string last_complete;
  std::string problem;  ///< a reason the walk stopped early other than the end of the file ("" when none)

  /// One sentence for an error message: what is wrong, where it breaks (topic and message index), what the
  /// readable part holds.
  std::string describe() const;
};

/// Walks the bag at `path` (see the file comment). Reads the file once, front to back.
BagDamage locate_bag_damage(const std::string& path);

}  // namespace radiomap::rosbag
