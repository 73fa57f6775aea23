#include "ground_station/mcap_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace alight::ground_station {
namespace {

// The format's opcodes (mcap.dev/spec).
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0b,
  kSummaryOffset = 0x0e,
  kDataEnd = 0x0f,
};
constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr size_t kMagicSize = 8;
constexpr size_t kChunkBytes = 1 << 20;

// Little-endian fields, as the format has them.
template <class T>
void le(std::string& out, T v) {
  for (size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xff));
}
void str(std::string& out, std::string_view s) {
  le<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out.append(s);
}
std::string record(Op op, const std::string& content) {
  std::string r;
  r.push_back(static_cast<char>(op));
  le<uint64_t>(r, content.size());
  return r + content;
}
unsigned long crc_of(unsigned long crc, std::string_view bytes) {
  return ::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()),
                 static_cast<uInt>(bytes.size()));
}

}  // namespace

McapWriter::~McapWriter() {
  if (file_) std::fclose(file_);
}

std::string McapWriter::open(const std::string& path, bool replace, std::string_view profile,
                             std::string_view library) {
  file_ = std::fopen(path.c_str(), replace ? "wb" : "wbx");
  if (!file_) {
    return errno == EEXIST ? path + " exists (--force replaces it)"
                           : path + ": " + std::strerror(errno);
  }
  path_ = path;
  data_crc_ = crc32(0L, Z_NULL, 0);
  put(std::string(kMagic, kMagicSize));
  std::string h;
  str(h, profile);
  str(h, library);
  put(record(kHeader, h));
  return {};
}

void McapWriter::put(const std::string& bytes) {
  if (!file_ || !error_.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    error_ = path_ + ": " + std::strerror(errno);
  data_crc_ = crc_of(data_crc_, bytes);
  offset_ += bytes.size();
}

uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                std::string_view data) {
  const uint16_t id = ++schemas_;
  std::string s;
  le<uint16_t>(s, id);
  str(s, name);
  str(s, encoding);
  str(s, data);  // its bytes, length-prefixed as a string is
  const std::string r = record(kSchema, s);
  schema_records_ += r;
  chunk_ += r;
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, std::string_view topic,
                                 std::string_view message_encoding) {
  const uint16_t id = ++channels_;
  std::string c;
  le<uint16_t>(c, id);
  le<uint16_t>(c, schema_id);
  str(c, topic);
  str(c, message_encoding);
  le<uint32_t>(c, 0);  // no metadata
  const std::string r = record(kChannel, c);
  channel_records_ += r;
  chunk_ += r;
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                       std::string_view data) {
  std::string m;
  le<uint16_t>(m, channel_id);
  le<uint32_t>(m, sequence_[channel_id]++);
  le<uint64_t>(m, log_time_ns);
  le<uint64_t>(m, publish_time_ns);
  m.append(data);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(kMessage, m);
  if (!chunk_has_messages_) {
    chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  if (message_count_ == 0) first_ns_ = last_ns_ = log_time_ns;
  first_ns_ = std::min(first_ns_, log_time_ns);
  last_ns_ = std::max(last_ns_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= kChunkBytes) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci{};
  ci.start_ns = chunk_has_messages_ ? chunk_start_ns_ : 0;
  ci.end_ns = chunk_has_messages_ ? chunk_end_ns_ : 0;
  ci.offset = offset_;
  ci.records_size = chunk_.size();
  std::string c;
  le<uint64_t>(c, ci.start_ns);
  le<uint64_t>(c, ci.end_ns);
  le<uint64_t>(c, chunk_.size());
  le<uint32_t>(c, static_cast<uint32_t>(crc_of(crc32(0L, Z_NULL, 0), chunk_)));
  str(c, "");  // not compressed: JPEG, the bulk of a flight, would not shrink
  le<uint64_t>(c, chunk_.size());
  c += chunk_;
  put(record(kChunk, c));
  ci.length = offset_ - ci.offset;
  const uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string mi;
    le<uint16_t>(mi, channel);
    le<uint32_t>(mi, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      le<uint64_t>(mi, t);
      le<uint64_t>(mi, at);
    }
    ci.index_offsets[channel] = offset_;
    put(record(kMessageIndex, mi));
  }
  ci.index_length = offset_ - index_start;
  chunks_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

std::string McapWriter::close() {
  if (!file_) return error_;
  flush_chunk();
  std::string de;
  le<uint32_t>(de, static_cast<uint32_t>(data_crc_));
  put(record(kDataEnd, de));

  // The summary: each group of one opcode together, located by its summary offset.
  const uint64_t summary_start = offset_;
  unsigned long summary_crc = crc32(0L, Z_NULL, 0);
  std::vector<std::tuple<Op, uint64_t, uint64_t>> groups;
  const auto group = [&](Op op, const std::string& bytes) {
    if (bytes.empty()) return;
    groups.emplace_back(op, offset_, bytes.size());
    summary_crc = crc_of(summary_crc, bytes);
    put(bytes);
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::string st;
  le<uint64_t>(st, message_count_);
  le<uint16_t>(st, schemas_);
  le<uint32_t>(st, channels_);
  le<uint32_t>(st, 0);  // attachments
  le<uint32_t>(st, 0);  // metadata
  le<uint32_t>(st, static_cast<uint32_t>(chunks_.size()));
  le<uint64_t>(st, first_ns_);
  le<uint64_t>(st, last_ns_);
  le<uint32_t>(st, static_cast<uint32_t>(channel_counts_.size() * 10));
  for (const auto& [channel, n] : channel_counts_) {
    le<uint16_t>(st, channel);
    le<uint64_t>(st, n);
  }
  group(kStatistics, record(kStatistics, st));
  std::string indexes;
  for (const auto& ci : chunks_) {
    std::string r;
    le<uint64_t>(r, ci.start_ns);
    le<uint64_t>(r, ci.end_ns);
    le<uint64_t>(r, ci.offset);
    le<uint64_t>(r, ci.length);
    le<uint32_t>(r, static_cast<uint32_t>(ci.index_offsets.size() * 10));
    for (const auto& [channel, at] : ci.index_offsets) {
      le<uint16_t>(r, channel);
      le<uint64_t>(r, at);
    }
    le<uint64_t>(r, ci.index_length);
    str(r, "");
    le<uint64_t>(r, ci.records_size);
    le<uint64_t>(r, ci.records_size);
    indexes += record(kChunkIndex, r);
  }
  group(kChunkIndex, indexes);
  const uint64_t summary_offset_start = offset_;
  std::string offsets;
  for (const auto& [op, start, length] : groups) {
    std::string so;
    so.push_back(static_cast<char>(op));
    le<uint64_t>(so, start);
    le<uint64_t>(so, length);
    offsets += record(kSummaryOffset, so);
  }
  summary_crc = crc_of(summary_crc, offsets);
  put(offsets);
  // The footer's CRC covers the summary up to and including its own two offsets.
  std::string footer;
  footer.push_back(static_cast<char>(kFooter));
  le<uint64_t>(footer, 20);
  le<uint64_t>(footer, summary_start);
  le<uint64_t>(footer, summary_offset_start);
  summary_crc = crc_of(summary_crc, footer);
  le<uint32_t>(footer, static_cast<uint32_t>(summary_crc));
  put(footer + std::string(kMagic, kMagicSize));
  if (std::fclose(file_) != 0 && error_.empty()) error_ = path_ + ": " + std::strerror(errno);
  file_ = nullptr;
  return error_;
}

}  // namespace alight::ground_station
