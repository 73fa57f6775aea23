#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "protocol/frame.hpp"
#include "protocol/messages.hpp"

// The flight recorder's file: one append-only file a process, in the link's own frame format
// (protocol/frame.hpp), so the resynchronising decoder reads it. The first record is a header
// (program, versions, the configuration as loaded, the clocks at start); then every message the
// process sent or received, every mocap sample and every event, each stamped on the process's
// clock. A record is whole or it is not there: a file cut at any byte reads up to its last whole
// record, and a corrupt record is skipped with the rest still read.
namespace alight::protocol::log {

// Frame types of the log's own records, apart from the link's message types.
enum class RecordType : uint8_t { kHeader = 0x40, kMessage = 0x41, kMocap = 0x42, kEvent = 0x43 };

inline constexpr uint16_t kFormatVersion = 1;

struct Header {
  uint16_t format_version = kFormatVersion;
  uint8_t protocol_version = kProtocolVersion;
  std::string program;           // "ground_station 0.1.0"
  std::string clock;             // what time_ns counts: "steady" (CLOCK_MONOTONIC) or "sim"
  int64_t clock_at_start_ns = 0; // the process clock when the log was opened...
  int64_t unix_at_start_ns = 0;  // ...and the wall clock then, to place the log in a day
  std::string config;            // the configuration as loaded, overrides included (YAML)
  bool operator==(const Header&) const = default;
  // A time on the process clock in Unix time, through the pair of clocks above (a default
  // header, for a log without one, keeps the clock's own numbers).
  int64_t unix_ns(int64_t time_ns) const { return time_ns - clock_at_start_ns + unix_at_start_ns; }
};

enum class Direction : uint8_t { kReceived = 1, kSent = 2 };

struct MessageRecord {
  int64_t time_ns = 0;
  Direction direction = Direction::kReceived;
  uint32_t session = 0;  // the ground station's session id of the peer; 0 on the drone
  Message message;
};

struct MocapRecord {
  int64_t time_ns = 0;  // arrival, on the process clock
  std::string body;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  bool velocity_valid = false;
  double server_time_s = 0;
};

struct EventRecord {
  int64_t time_ns = 0;
  std::string text;  // "mission: Descend (aligned)", "session 3 connected", ...
};

using Record = std::variant<Header, MessageRecord, MocapRecord, EventRecord>;

// One record as frame bytes; sequence numbers a record's place in the file.
void encode_record(const Record& r, uint32_t sequence, std::vector<uint8_t>& out);

// Appends records to a file. Thread-safe: the link's, the mocap's and the pipeline's threads
// all record. Writes go through a buffer that flush() empties (the binaries flush once a
// second and at exit); a crash loses at most that buffer, never a record's integrity.
class Writer {
 public:
  Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer();

  // Creates path (an existing file is an error: logs are never overwritten) and writes the
  // header. Empty on success, else why not.
  std::string open(const std::string& path, const Header& header);
  bool is_open() const { return file_ != nullptr; }
  void append(const Record& r);
  void flush();
  void close();
  uint64_t records() const;
  uint64_t bytes() const;
  uint64_t write_errors() const;
  const std::string& path() const { return path_; }

 private:
  mutable std::mutex mu_;
  std::FILE* file_ = nullptr;
  std::string path_;
  std::vector<uint8_t> scratch_;
  uint32_t sequence_ = 0;
  uint64_t records_ = 0, bytes_ = 0, write_errors_ = 0;
};

struct ReadStats {
  uint64_t records = 0;
  uint64_t corrupt = 0;          // frames skipped: bad CRC, bad header, undecodable payload
  uint64_t unknown = 0;          // whole frames of a type this version does not know
  uint64_t truncated_bytes = 0;  // a cut record at the end (or before an append after a crash)
  uint64_t garbage_bytes = 0;
  std::vector<std::string> warnings;  // one line per problem, with its byte offset, up to kMaxLogWarnings
};
// Past this many, a damaged file's problems are counted in one last line, not listed: a
// crafted file of a million bad records must not cost a million strings.
inline constexpr size_t kMaxLogWarnings = 100;

// Reads a log record by record. It holds the decoder's buffer and one read chunk, however long
// the file (ten minutes of 60 Hz camera frames is about 2.8 GB), and its work is linear in the
// file's size whatever the bytes are (see FrameDecoder). Whatever is damaged is skipped and
// counted; a log without its header reads, with a warning.
class Reader {
 public:
  // Bytes in memory, which must outlive the reader.
  explicit Reader(std::span<const uint8_t> bytes = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // A file instead; false, with why in `error`, when it cannot be opened.
  bool open(const std::string& path, std::string& error);
  // The next record in file order; false at the end (or at a read error, with a warning).
  bool next(Record& out);
  // What was skipped; whole once next() has returned false.
  const ReadStats& stats() const { return stats_; }

 private:
  bool take(const DecodeResult& r, Record& out);
  void refill();
  void finish_stats();

  std::FILE* file_ = nullptr;
  std::vector<uint8_t> chunk_;
  std::span<const uint8_t> pending_;
  uint64_t consumed_ = 0;  // bytes of the input given to the decoder
  bool finishing_ = false, ended_ = false, first_is_header_ = false;
  uint64_t unlisted_ = 0;
  FrameDecoder decoder_{kMaxPayload,
                        kOldestReadableVersion};  // a log of an older version reads too
  ReadStats stats_;
};

// A whole log in memory, for the tests and the fuzz target: every record of Reader(bytes).
void read_log_bytes(std::span<const uint8_t> bytes, std::vector<Record>& out, ReadStats& stats);

}  // namespace alight::protocol::log
