#include "ground_station/mcap_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "protocol/wire.hpp"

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

using Bytes = std::vector<uint8_t>;

// The format's strings and byte arrays: a u32 length, then the bytes.
void str(protocol::ByteWriter& w, std::string_view s) {
  w.u32(static_cast<uint32_t>(s.size()));
  w.bytes({reinterpret_cast<const uint8_t*>(s.data()), s.size()});
}
Bytes record(Op op, const Bytes& content) {
  Bytes r;
  protocol::ByteWriter w(r);
  w.u8(op);
  w.u64(content.size());
  w.bytes(content);
  return r;
}
unsigned long crc_of(unsigned long crc, const Bytes& bytes) {
  return ::crc32(crc, bytes.data(), static_cast<uInt>(bytes.size()));
}
void append(Bytes& to, const Bytes& more) { to.insert(to.end(), more.begin(), more.end()); }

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
  put(Bytes(kMagic, kMagic + kMagicSize));
  Bytes h;
  protocol::ByteWriter w(h);
  str(w, profile);
  str(w, library);
  put(record(kHeader, h));
  return {};
}

void McapWriter::put(const Bytes& bytes) {
  if (!file_ || !error_.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    error_ = path_ + ": " + std::strerror(errno);
  data_crc_ = crc_of(data_crc_, bytes);
  offset_ += bytes.size();
}

uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                std::string_view data) {
  const uint16_t id = ++schemas_;
  Bytes s;
  protocol::ByteWriter w(s);
  w.u16(id);
  str(w, name);
  str(w, encoding);
  str(w, data);  // its bytes, length-prefixed as a string is
  const Bytes r = record(kSchema, s);
  append(schema_records_, r);
  append(chunk_, r);
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, std::string_view topic,
                                 std::string_view message_encoding) {
  const uint16_t id = ++channels_;
  Bytes c;
  protocol::ByteWriter w(c);
  w.u16(id);
  w.u16(schema_id);
  str(w, topic);
  str(w, message_encoding);
  w.u32(0);  // no metadata
  const Bytes r = record(kChannel, c);
  append(channel_records_, r);
  append(chunk_, r);
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                       std::string_view data) {
  Bytes m;
  protocol::ByteWriter w(m);
  w.u16(channel_id);
  w.u32(sequence_[channel_id]++);
  w.u64(log_time_ns);
  w.u64(publish_time_ns);
  w.bytes({reinterpret_cast<const uint8_t*>(data.data()), data.size()});
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  append(chunk_, record(kMessage, m));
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
  Bytes c;
  protocol::ByteWriter w(c);
  w.u64(ci.start_ns);
  w.u64(ci.end_ns);
  w.u64(chunk_.size());
  w.u32(static_cast<uint32_t>(crc_of(crc32(0L, Z_NULL, 0), chunk_)));
  str(w, "");  // not compressed: JPEG, the bulk of a flight, would not shrink
  w.u64(chunk_.size());
  w.bytes(chunk_);
  put(record(kChunk, c));
  ci.length = offset_ - ci.offset;
  const uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    Bytes mi;
    protocol::ByteWriter iw(mi);
    iw.u16(channel);
    iw.u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      iw.u64(t);
      iw.u64(at);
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
  Bytes de;
  protocol::ByteWriter(de).u32(static_cast<uint32_t>(data_crc_));
  put(record(kDataEnd, de));

  // The summary: each group of one opcode together, located by its summary offset.
  const uint64_t summary_start = offset_;
  unsigned long summary_crc = crc32(0L, Z_NULL, 0);
  std::vector<std::tuple<Op, uint64_t, uint64_t>> groups;
  const auto group = [&](Op op, const Bytes& bytes) {
    if (bytes.empty()) return;
    groups.emplace_back(op, offset_, bytes.size());
    summary_crc = crc_of(summary_crc, bytes);
    put(bytes);
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  Bytes st;
  protocol::ByteWriter sw(st);
  sw.u64(message_count_);
  sw.u16(schemas_);
  sw.u32(channels_);
  sw.u32(0);  // attachments
  sw.u32(0);  // metadata
  sw.u32(static_cast<uint32_t>(chunks_.size()));
  sw.u64(first_ns_);
  sw.u64(last_ns_);
  sw.u32(static_cast<uint32_t>(channel_counts_.size() * 10));
  for (const auto& [channel, n] : channel_counts_) {
    sw.u16(channel);
    sw.u64(n);
  }
  group(kStatistics, record(kStatistics, st));
  Bytes indexes;
  for (const auto& ci : chunks_) {
    Bytes r;
    protocol::ByteWriter rw(r);
    rw.u64(ci.start_ns);
    rw.u64(ci.end_ns);
    rw.u64(ci.offset);
    rw.u64(ci.length);
    rw.u32(static_cast<uint32_t>(ci.index_offsets.size() * 10));
    for (const auto& [channel, at] : ci.index_offsets) {
      rw.u16(channel);
      rw.u64(at);
    }
    rw.u64(ci.index_length);
    str(rw, "");
    rw.u64(ci.records_size);
    rw.u64(ci.records_size);
    append(indexes, record(kChunkIndex, r));
  }
  group(kChunkIndex, indexes);
  const uint64_t summary_offset_start = offset_;
  Bytes offsets;
  for (const auto& [op, start, length] : groups) {
    Bytes so;
    protocol::ByteWriter ow(so);
    ow.u8(op);
    ow.u64(start);
    ow.u64(length);
    append(offsets, record(kSummaryOffset, so));
  }
  summary_crc = crc_of(summary_crc, offsets);
  put(offsets);
  // The footer's CRC covers the summary up to and including its own two offsets.
  Bytes footer;
  protocol::ByteWriter fw(footer);
  fw.u8(kFooter);
  fw.u64(20);
  fw.u64(summary_start);
  fw.u64(summary_offset_start);
  summary_crc = crc_of(summary_crc, footer);
  fw.u32(static_cast<uint32_t>(summary_crc));
  fw.bytes({reinterpret_cast<const uint8_t*>(kMagic), kMagicSize});
  put(footer);
  if (std::fclose(file_) != 0 && error_.empty()) error_ = path_ + ": " + std::strerror(errno);
  file_ = nullptr;
  return error_;
}

}  // namespace alight::ground_station
