// The walk over a damaged bag's records (bag_damage.hpp).
#include "radiomap/rosbag/bag_damage.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstring>
#include <fstream>
#include <map>
#include <optional>

namespace radiomap::rosbag {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof kMagic - 1;
constexpr std::uint32_t kMaxChunkBytes = 1u << 30;  // a larger uncompressed size is taken for damage
constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpChunk = 0x05, kOpChunkInfo = 0x06,
                       kOpConnection = 0x07;

std::uint32_t u32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);  // the format is little-endian, as is every machine radiomap builds for
  return v;
}

std::uint64_t u64(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

/// A record header's fields (name -> raw value bytes); nullopt when the header is malformed.
std::optional<std::map<std::string, std::string>> fields(const std::string& header) {
  std::map<std::string, std::string> f;
  std::size_t at = 0;
  while (at < header.size()) {
    if (header.size() - at < 4) return std::nullopt;
    const std::uint32_t len = u32(header.data() + at);
    at += 4;
    if (len > header.size() - at) return std::nullopt;
    const std::string field = header.substr(at, len);
    at += len;
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) return std::nullopt;
    f[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return f;
}

int op_of(const std::map<std::string, std::string>& f) {
  const auto it = f.find("op");
  return it != f.end() && it->second.size() == 1 ? static_cast<std::uint8_t>(it->second[0]) : -1;
}

std::optional<std::uint32_t> u32_field(const std::map<std::string, std::string>& f, const char* name) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) return std::nullopt;
  return u32(it->second.data());
}

/// Counts per topic, connections mapped to topics (several connections may share a topic).
class Tally {
 public:
  explicit Tally(BagDamage& d) : d_(d) {}

  void connection(std::uint32_t conn, const std::string& topic, const std::string& data) {
    auto& slot = conn_topic_[conn];
    if (!slot.empty()) return;
    slot = topic;
    if (topic_index_.count(topic)) return;
    topic_index_[topic] = d_.topics.size();
    pending_.push_back(0);
    BagTopicCount t;
    t.topic = topic;
    if (const auto h = fields(data)) {
      const auto it = h->find("type");
      if (it != h->end()) t.type = it->second;
    }
    d_.topics.push_back(t);
  }

  /// The topic of a message on `conn` ("" when its connection record was never seen).
  std::string topic_of(std::uint32_t conn) const {
    const auto it = conn_topic_.find(conn);
    return it == conn_topic_.end() ? std::string() : it->second;
  }

  /// Messages on `topic` so far, the cut chunk's included (the index the next one has).
  std::size_t count_of(const std::string& topic) const {
    const auto it = topic_index_.find(topic);
    if (it == topic_index_.end()) return 0;
    const auto& t = d_.topics[it->second];
    return t.messages + pending_[it->second];
  }

  /// A complete message record (counted as pending until its chunk's trailing records read whole).
  void message(std::uint32_t conn) {
    const std::string topic = topic_of(conn);
    const auto it = topic_index_.find(topic);
    if (it == topic_index_.end()) return;
    d_.last_complete = "topic '" + topic + "' message " + std::to_string(count_of(topic));
    ++pending_[it->second];
  }

  /// The pending chunk and its trailing records read whole: a reindex keeps its messages.
  void commit(bool had_chunk) {
    for (std::size_t i = 0; i < d_.topics.size(); ++i) d_.topics[i].messages += pending_[i];
    pending_.assign(d_.topics.size(), 0);
    if (had_chunk) ++d_.recovered_chunks;
  }

  /// The walk stopped at damage: the pending messages are lost to a reindex.
  void drop() {
    for (std::size_t i = 0; i < d_.topics.size(); ++i) d_.topics[i].messages_lost_to_reindex += pending_[i];
    pending_.assign(d_.topics.size(), 0);
  }

 private:
  BagDamage& d_;
  std::map<std::uint32_t, std::string> conn_topic_;
  std::map<std::string, std::size_t> topic_index_;
  std::vector<std::size_t> pending_;  ///< per topic, messages of the chunk not yet committed
};

/// Walks the records inside one chunk's (uncompressed) data. `complete` says whether the chunk's data is all
/// there; when it is not, the first record that runs past the end names the first message lost.
void walk_chunk(const std::string& data, bool complete, Tally& tally, BagDamage& d) {
  std::size_t at = 0;
  while (at < data.size()) {
    if (data.size() - at < 4) break;
    const std::uint32_t hlen = u32(data.data() + at);
    if (hlen > data.size() - at - 4) break;
    const auto f = fields(data.substr(at + 4, hlen));
    if (!f) {
      d.problem = "a record inside a chunk has a malformed header";
      return;
    }
    const std::size_t data_at = at + 4 + hlen;
    const auto conn = u32_field(*f, "conn");
    const int op = op_of(*f);
    const bool have_len = data.size() - data_at >= 4;
    const std::uint32_t dlen = have_len ? u32(data.data() + data_at) : 0;
    if (!have_len || dlen > data.size() - data_at - 4) {
      if (!complete && op == kOpMessage && conn) {
        const std::string topic = tally.topic_of(*conn);
        if (!topic.empty()) d.first_lost = "topic '" + topic + "' message " + std::to_string(tally.count_of(topic));
      }
      return;
    }
    if (op == kOpConnection && conn) {
      const auto t = f->find("topic");
      if (t != f->end()) tally.connection(*conn, t->second, data.substr(data_at + 4, dlen));
    } else if (op == kOpMessage && conn) {
      tally.message(*conn);
    }
    at = data_at + 4 + dlen;
  }
}

/// Decompresses a whole chunk; nullopt when the codec refuses it.
std::optional<std::string> decompress(const std::string& compression, std::string in, std::uint32_t size) {
  if (compression == "none") return in.size() == size ? std::optional<std::string>(std::move(in)) : std::nullopt;
  if (size > kMaxChunkBytes) return std::nullopt;
  std::string out(size, '\0');
  if (compression == "bz2") {
    unsigned int n = size;
    if (BZ2_bzBuffToBuffDecompress(out.data(), &n, in.data(), static_cast<unsigned int>(in.size()), 0, 0) != BZ_OK ||
        n != size)
      return std::nullopt;
    return out;
  }
  if (compression == "lz4") {
    unsigned int n = size;
    if (roslz4_buffToBuffDecompress(in.data(), static_cast<unsigned int>(in.size()), out.data(), &n) != ROSLZ4_OK ||
        n != size)
      return std::nullopt;
    return out;
  }
  return std::nullopt;
}

std::string what_cut(const std::map<std::string, std::string>& f, std::size_t chunk_number) {
  switch (op_of(f)) {
    case kOpBagHeader:
      return "the bag header";
    case kOpChunk: {
      const auto c = f.find("compression");
      return "chunk " + std::to_string(chunk_number) + " (" + (c == f.end() ? "?" : c->second) + ")";
    }
    case kOpConnection:
      return "a connection record of the index";
    case 0x04:
      return "a message index record";
    case 0x06:
      return "a chunk-info record of the index";
    default:
      return "a record";
  }
}

}  // namespace

BagDamage locate_bag_damage(const std::string& path) {
  BagDamage d;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    d.problem = "cannot open the file";
    return d;
  }
  in.seekg(0, std::ios::end);
  d.file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  const auto read_at = [&](std::uint64_t pos, std::size_t n, std::string& out) {
    out.assign(n, '\0');
    in.clear();
    in.seekg(static_cast<std::streamoff>(pos));
    in.read(out.data(), static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(in.gcount()) == n;
  };
  std::string buf;
  if (!read_at(0, kMagicSize, buf) || buf != kMagic) {
    d.problem = "not a ROS 1 bag of format 2.0 (no '#ROSBAG V2.0' line)";
    return d;
  }
  d.version2 = true;
  Tally tally(d);
  std::uint64_t pos = kMagicSize;
  bool seen_header = false;
  bool pending_chunk = false;  // a whole chunk whose trailing records are still being read
  while (pos < d.file_size) {
    const std::uint64_t record_at = pos;
    const auto cut = [&](const std::string& what) {
      d.truncated = true;
      d.cut_at = record_at;
      d.cut_record = what;
    };
    if (!read_at(pos, 4, buf)) {
      cut("a record's length");
      break;
    }
    const std::uint32_t hlen = u32(buf.data());
    std::string header;
    if (hlen > d.file_size - pos - 4 || !read_at(pos + 4, hlen, header)) {
      cut("a record's header");
      break;
    }
    const auto f = fields(header);
    if (!f) {
      d.problem = "the record at byte " + std::to_string(record_at) + " has a malformed header";
      break;
    }
    const int op = op_of(*f);
    if (op == kOpChunk) {  // the previous chunk's trailing records all read whole: a reindex keeps it
      tally.commit(pending_chunk);
      pending_chunk = false;
    }
    pos += 4 + hlen;
    if (!read_at(pos, 4, buf)) {
      cut(what_cut(*f, d.complete_chunks + 1));
      break;
    }
    const std::uint32_t dlen = u32(buf.data());
    pos += 4;
    const bool whole = dlen <= d.file_size - pos;
    if (op == kOpBagHeader && !seen_header) {
      seen_header = true;
      const auto it = f->find("index_pos");
      if (it != f->end() && it->second.size() == 8) d.index_pos = u64(it->second.data());
      d.chunk_count = u32_field(*f, "chunk_count").value_or(0);
      d.connection_count = u32_field(*f, "conn_count").value_or(0);
    }
    if (op == kOpChunk) {
      const auto comp = f->find("compression");
      const auto size = u32_field(*f, "size");
      const std::string compression = comp == f->end() ? "" : comp->second;
      std::string data;
      read_at(pos, whole ? dlen : static_cast<std::size_t>(d.file_size - pos), data);
      if (whole) {
        if (const auto raw = size ? decompress(compression, std::move(data), *size) : std::nullopt) {
          walk_chunk(*raw, true, tally, d);
        } else {
          d.problem = "chunk " + std::to_string(d.complete_chunks + 1) + " at byte " + std::to_string(record_at) +
                      " does not decompress (" + compression + ")";
          break;
        }
        ++d.complete_chunks;
        pending_chunk = true;
      } else {
        if (compression == "none") walk_chunk(data, false, tally, d);  // a raw chunk can be read up to the cut
        cut(what_cut(*f, d.complete_chunks + 1));
        break;
      }
    } else if (op == kOpChunkInfo && whole) {
      if (d.index_pos != 0 && record_at >= d.index_pos) ++d.index_chunk_infos;
    } else if (op == kOpConnection && whole) {  // the index's copy of the connections (all seen in chunks)
      if (d.index_pos != 0 && record_at >= d.index_pos) ++d.index_connections;
      std::string data;
      read_at(pos, dlen, data);
      const auto conn = u32_field(*f, "conn");
      const auto t = f->find("topic");
      if (conn && t != f->end()) tally.connection(*conn, t->second, data);
    } else if (!whole) {
      cut(what_cut(*f, d.complete_chunks + 1));
      break;
    }
    pos += dlen;
  }
  if (d.truncated || !d.problem.empty())
    tally.drop();
  else
    tally.commit(pending_chunk);
  d.index_missing = d.index_pos == 0 || d.index_pos >= d.file_size || d.index_chunk_infos < d.chunk_count ||
                    d.index_connections < d.connection_count;
  return d;
}

std::string BagDamage::describe() const {
  if (!version2) return problem.empty() ? "not a ROS 1 bag" : problem;
  std::string s;
  if (truncated) {
    s = "truncated: the file ends (" + std::to_string(file_size) + " bytes) inside " + cut_record + " at byte " +
        std::to_string(cut_at);
    if (index_pos != 0 && index_pos >= file_size)
      s += ", before the index it names at byte " + std::to_string(index_pos) + " (cut short)";
    else if (index_pos == 0)
      s += "; no index was written (the recording was not closed)";
  } else if (index_missing) {
    if (index_pos == 0)
      s = "no index was written (the recording was not closed)";
    else if (index_pos >= file_size)
      s = "the index it names at byte " + std::to_string(index_pos) + " is beyond its end";
    else
      s = "the index at byte " + std::to_string(index_pos) + " is incomplete (" + std::to_string(index_chunk_infos) +
          " of " + std::to_string(chunk_count) + " chunk-info records, " + std::to_string(index_connections) + " of " +
          std::to_string(connection_count) + " connections)";
  } else {
    s = "its records read whole";
  }
  if (!problem.empty()) s += "; " + problem;
  if (!first_lost.empty()) s += "; the first message lost is " + first_lost;
  if (!last_complete.empty()) s += "; the last complete message is " + last_complete;
  s += "; 'rosbag reindex' keeps " + std::to_string(recovered_chunks) + " chunk" + (recovered_chunks == 1 ? "" : "s") +
       " of " + std::to_string(complete_chunks) + " whole:";
  if (topics.empty()) s += " no messages";
  std::size_t lost = 0;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const auto& t = topics[i];
    s += std::string(i ? ", " : " ") + std::to_string(t.messages) + " message" + (t.messages == 1 ? "" : "s") +
         " on '" + t.topic + "'" + (t.type.empty() ? "" : " (" + t.type + ")");
    lost += t.messages_lost_to_reindex;
  }
  if (lost > 0)
    s += "; " + std::to_string(lost) + " more complete message" + (lost == 1 ? "" : "s") +
         " before the damage would be lost with the damaged chunk";
  return s;
}

}  // namespace radiomap::rosbag
