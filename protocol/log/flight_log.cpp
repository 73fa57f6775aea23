#include "protocol/log/flight_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

#include "protocol/codec.hpp"
#include "protocol/wire.hpp"

namespace alight::protocol::log {
namespace {

constexpr size_t kMaxBodyName = 64;
constexpr uint32_t kMaxText = 1u << 20;  // a configuration snapshot or an event line

void long_str(ByteWriter& w, const std::string& s) {
  const size_t n = std::min<size_t>(s.size(), kMaxText);
  w.u32(static_cast<uint32_t>(n));
  w.bytes(std::span(reinterpret_cast<const uint8_t*>(s.data()), n));
}

std::string long_str(ByteReader& r) {
  const uint32_t n = r.u32();
  if (n > kMaxText) {
    r.bytes(r.remaining() + 1);  // fails the reader
    return {};
  }
  const auto b = r.bytes(n);
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

void vec3(ByteWriter& w, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) w.f64(v[i]);
}
Eigen::Vector3d vec3(ByteReader& r) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = r.f64();
  return v;
}

struct Encoder {
  ByteWriter& w;
  RecordType operator()(const Header& h) const {
    w.u16(h.format_version);
    w.u8(h.protocol_version);
    w.str(h.program, 255);
    w.str(h.clock, 255);
    w.i64(h.clock_at_start_ns);
    w.i64(h.unix_at_start_ns);
    long_str(w, h.config);
    return RecordType::kHeader;
  }
  RecordType operator()(const MessageRecord& m) const {
    w.i64(m.time_ns);
    w.u8(static_cast<uint8_t>(m.direction));
    w.u32(m.session);
    w.u8(static_cast<uint8_t>(type_of(m.message)));
    std::vector<uint8_t> payload;
    encode_payload(m.message, payload);
    w.bytes(payload);
    return RecordType::kMessage;
  }
  RecordType operator()(const MocapRecord& m) const {
    w.i64(m.time_ns);
    w.str(m.body, kMaxBodyName);
    vec3(w, m.p_world);
    w.f64(m.q_world_body.w());
    vec3(w, m.q_world_body.vec());
    vec3(w, m.v_world);
    w.boolean(m.velocity_valid);
    w.f64(m.server_time_s);
    return RecordType::kMocap;
  }
  RecordType operator()(const EventRecord& e) const {
    w.i64(e.time_ns);
    long_str(w, e.text);
    return RecordType::kEvent;
  }
};

// The record in a whole frame; false when its payload does not decode.
bool decode_record(const FrameView& f, Record& out) {
  ByteReader r(f.payload);
  switch (static_cast<RecordType>(f.header.type)) {
    case RecordType::kHeader: {
      Header h;
      h.format_version = r.u16();
      h.protocol_version = r.u8();
      h.program = r.str(255);
      h.clock = r.str(255);
      h.clock_at_start_ns = r.i64();
      h.unix_at_start_ns = r.i64();
      h.config = long_str(r);
      if (!r.ok() || r.remaining() != 0) return false;
      out = std::move(h);
      return true;
    }
    case RecordType::kMessage: {
      MessageRecord m;
      m.time_ns = r.i64();
      const uint8_t dir = r.u8();
      m.session = r.u32();
      const uint8_t type = r.u8();
      if (!r.ok() || (dir != 1 && dir != 2)) return false;
      m.direction = static_cast<Direction>(dir);
      if (decode_payload(static_cast<MessageType>(type), r.bytes(r.remaining()), m.message,
                         f.header.version))
        return false;
      out = std::move(m);
      return true;
    }
    case RecordType::kMocap: {
      MocapRecord m;
      m.time_ns = r.i64();
      m.body = r.str(kMaxBodyName);
      m.p_world = vec3(r);
      const double w = r.f64();
      const Eigen::Vector3d xyz = vec3(r);
      m.q_world_body = Eigen::Quaterniond(w, xyz.x(), xyz.y(), xyz.z());
      m.v_world = vec3(r);
      m.velocity_valid = r.boolean();
      m.server_time_s = r.f64();
      if (!r.ok() || r.remaining() != 0 || !m.p_world.allFinite() || !std::isfinite(w)) return false;
      out = std::move(m);
      return true;
    }
    case RecordType::kEvent: {
      EventRecord e;
      e.time_ns = r.i64();
      e.text = long_str(r);
      if (!r.ok() || r.remaining() != 0) return false;
      out = std::move(e);
      return true;
    }
  }
  return false;
}

bool known_type(uint8_t t) { return t >= 0x40 && t <= 0x43; }

}  // namespace

void encode_record(const Record& r, uint32_t sequence, std::vector<uint8_t>& out) {
  std::vector<uint8_t> payload;
  ByteWriter w(payload);
  const RecordType type = std::visit(Encoder{w}, r);
  append_frame(static_cast<uint8_t>(type), sequence, payload, out);
}

Writer::~Writer() { close(); }

std::string Writer::open(const std::string& path, const Header& header) {
  std::lock_guard lock(mu_);
  // "x": never overwrite a log; a name collision is an error the operator should see.
  file_ = std::fopen(path.c_str(), "wbx");
  if (!file_) return path + ": " + std::strerror(errno);
  path_ = path;
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
  scratch_.clear();
  encode_record(header, sequence_++, scratch_);
  if (std::fwrite(scratch_.data(), 1, scratch_.size(), file_) != scratch_.size() || std::fflush(file_) != 0) {
    const std::string why = path + ": " + std::strerror(errno);
    std::fclose(file_);
    file_ = nullptr;
    return why;
  }
  ++records_;
  bytes_ += scratch_.size();
  return {};
}

void Writer::append(const Record& r) {
  std::lock_guard lock(mu_);
  if (!file_) return;
  scratch_.clear();
  encode_record(r, sequence_++, scratch_);
  if (std::fwrite(scratch_.data(), 1, scratch_.size(), file_) != scratch_.size()) {
    ++write_errors_;
    return;
  }
  ++records_;
  bytes_ += scratch_.size();
}

void Writer::flush() {
  std::lock_guard lock(mu_);
  if (file_ && std::fflush(file_) != 0) ++write_errors_;
}

void Writer::close() {
  std::lock_guard lock(mu_);
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

uint64_t Writer::records() const {
  std::lock_guard lock(mu_);
  return records_;
}
uint64_t Writer::bytes() const {
  std::lock_guard lock(mu_);
  return bytes_;
}
uint64_t Writer::write_errors() const {
  std::lock_guard lock(mu_);
  return write_errors_;
}

Reader::Reader(std::span<const uint8_t> bytes) : pending_(bytes) {}

Reader::~Reader() {
  if (file_) std::fclose(file_);
}

bool Reader::open(const std::string& path, std::string& error) {
  if (file_) std::fclose(file_);
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  chunk_.resize(256 * 1024);
  return true;
}

void Reader::refill() {
  const size_t n = std::fread(chunk_.data(), 1, chunk_.size(), file_);
  pending_ = {chunk_.data(), n};
  if (n > 0) return;
  if (std::ferror(file_)) {
    stats_.warnings.push_back("a read error at byte " + std::to_string(consumed_) + " (" + std::strerror(errno) +
                              "): the rest of the file is not read");
  }
  std::fclose(file_);
  file_ = nullptr;
}

bool Reader::take(const DecodeResult& r, Record& out) {
  const auto offset = [&] { return consumed_ - decoder_.buffered(); };
  const auto warn = [&](std::string line) {
    if (stats_.warnings.size() < kMaxLogWarnings) {
      stats_.warnings.push_back(std::move(line));
    } else {
      ++unlisted_;
    }
  };
  if (r.status == DecodeStatus::kComplete) {
    const auto& f = decoder_.frame();
    if (!known_type(f.header.type)) {
      ++stats_.unknown;
    } else if (decode_record(f, out)) {
      if (stats_.records++ == 0) first_is_header_ = std::holds_alternative<Header>(out);
      return true;
    } else {
      ++stats_.corrupt;
      warn("record " + std::to_string(f.header.sequence) + " near byte " + std::to_string(offset()) +
           ": its payload does not decode; skipped");
    }
  } else if (r.status == DecodeStatus::kInvalid) {
    if (r.error == make_error_code(Errc::kTruncatedFrame)) {
      if (stats_.truncated_bytes == 0) {
        stats_.truncated_bytes = decoder_.buffered() + r.skipped;
        warn("a record cut short at byte " + std::to_string(offset() - r.skipped) + " (" +
             std::to_string(stats_.truncated_bytes) + " bytes): the log ends mid-write");
      }
    } else if (r.error == make_error_code(Errc::kGarbage) || r.error == make_error_code(Errc::kBadHeaderCheck)) {
      stats_.garbage_bytes += r.skipped;  // bytes between records, or a false start in them
    } else {
      ++stats_.corrupt;
      warn("a damaged record near byte " + std::to_string(offset()) + " (" + r.error.message() + "); skipped");
    }
  }
  return false;
}

void Reader::finish_stats() {
  ended_ = true;
  if (unlisted_ > 0) stats_.warnings.push_back("and " + std::to_string(unlisted_) + " more problems like those above");
  if (!first_is_header_) stats_.warnings.push_back("no header record at the start: versions and configuration unknown");
}

bool Reader::next(Record& out) {
  while (!ended_) {
    if (finishing_) {
      const DecodeResult r = decoder_.finish();
      if (take(r, out)) return true;
      if (r.status == DecodeStatus::kNeedMore) finish_stats();
      continue;
    }
    if (pending_.empty() && file_) refill();
    const DecodeResult r = decoder_.feed(pending_);
    pending_ = pending_.subspan(r.consumed);
    consumed_ += r.consumed;
    if (take(r, out)) return true;
    if (r.status == DecodeStatus::kNeedMore && pending_.empty() && !file_) finishing_ = true;
  }
  return false;
}

void read_log_bytes(std::span<const uint8_t> bytes, std::vector<Record>& out, ReadStats& stats) {
  Reader reader(bytes);
  Record r;
  while (reader.next(r)) out.push_back(std::move(r));
  stats = reader.stats();
}

}  // namespace alight::protocol::log
