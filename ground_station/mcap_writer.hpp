#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

// An MCAP file (mcap.dev's container for timestamped messages, which Foxglove and the ROS 2
// tools open), written in one pass: messages go into uncompressed chunks of about 1 MiB, each
// followed by its per-channel message indexes, and the file ends with a summary (the schemas,
// the channels, the statistics and the chunk indexes, each group located by a summary offset)
// so that a reader can seek by time without reading the data section. CRCs are written for every
// chunk, the data section and the summary.
namespace alight::ground_station {

class McapWriter {
 public:
  McapWriter() = default;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  ~McapWriter();

  // Creates path; an existing file is replaced only with replace. Empty on success, else why not.
  std::string open(const std::string& path, bool replace, std::string_view profile,
                   std::string_view library);
  // Before the messages that use them. Ids count from 1 (a schema id of 0 means none).
  uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  uint16_t add_channel(uint16_t schema_id, std::string_view topic,
                       std::string_view message_encoding);
  void write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
             std::string_view data);
  // Writes the last chunk, the summary and the footer, and closes the file. Empty on success,
  // else the first error since open().
  std::string close();

  uint64_t messages() const { return message_count_; }

 private:
  struct ChunkIndex {
    uint64_t start_ns, end_ns, offset, length, index_length, records_size;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  void put(const std::vector<uint8_t>& bytes);  // to the file, counted and CRC'd
  void flush_chunk();

  std::FILE* file_ = nullptr;
  std::string path_, error_;
  uint64_t offset_ = 0;
  unsigned long data_crc_ = 0;                    // zlib's running CRC-32 of the file so far
  std::vector<uint8_t> schema_records_, channel_records_;  // copies, for the summary
  uint16_t schemas_ = 0, channels_ = 0;
  std::map<uint16_t, uint32_t> sequence_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, first_ns_ = 0, last_ns_ = 0;
  // The open chunk: its records, and each channel's (log time, offset in the records).
  std::vector<uint8_t> chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<ChunkIndex> chunks_;
};

}  // namespace alight::ground_station
