#include "protocol/vrpn/wire.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace alight::protocol::vrpn {

namespace {

class Category final : public std::error_category {
 public:
  const char* name() const noexcept override { return "alight.vrpn"; }
  std::string message(int c) const override {
    switch (static_cast<Errc>(c)) {
      case Errc::kBadCookie: return "not a VRPN cookie";
      case Errc::kUnsupportedVersion: return "VRPN major version other than 07";
      case Errc::kLengthTooSmall: return "message length below the header size";
      case Errc::kLengthTooLarge: return "message length above the maximum";
      case Errc::kBadDescription: return "malformed description";
      case Errc::kBadPayload: return "tracker payload too short";
      case Errc::kTruncatedDatagram: return "datagram ends inside a message";
      case Errc::kNameBeyondBounds: return "description beyond VRPN's bounds (a name over 99 bytes, or over 2000 ids): dropped";
      case Errc::kValueBeyondBounds:
        return "a report not finite or beyond a lab's bounds (position over 10 km, speed over 100 m/s, quaternion far "
               "from unit): dropped";
    }
    return "unknown VRPN error " + std::to_string(c);
  }
};

uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint64_t be64(const uint8_t* p) { return (uint64_t{be32(p)} << 32) | be32(p + 4); }
double bedouble(const uint8_t* p) { return std::bit_cast<double>(be64(p)); }

void put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}
void put64(std::vector<uint8_t>& out, uint64_t v) {
  put32(out, static_cast<uint32_t>(v >> 32));
  put32(out, static_cast<uint32_t>(v));
}
void putdouble(std::vector<uint8_t>& out, double d) { put64(out, std::bit_cast<uint64_t>(d)); }

constexpr std::string_view kCookiePrefix = "vrpn: ver. ";

std::optional<TrackerPayload> parse_tracker(std::span<const uint8_t> p, bool with_dt) {
  if (p.size() < (with_dt ? 72u : 64u)) return std::nullopt;
  TrackerPayload t;
  t.sensor = static_cast<int32_t>(be32(p.data()));
  // p[4..7] repeats the sensor as alignment filler; not relied on.
  const uint8_t* d = p.data() + 8;
  t.vec = {bedouble(d), bedouble(d + 8), bedouble(d + 16)};
  t.q = Eigen::Quaterniond(bedouble(d + 48), bedouble(d + 24), bedouble(d + 32), bedouble(d + 40));
  if (with_dt) t.dt = bedouble(d + 56);
  return t;
}

std::vector<uint8_t> tracker_payload(const TrackerPayload& t, bool with_dt) {
  std::vector<uint8_t> out;
  put32(out, static_cast<uint32_t>(t.sensor));
  put32(out, static_cast<uint32_t>(t.sensor));
  for (int i = 0; i < 3; ++i) putdouble(out, t.vec[i]);
  putdouble(out, t.q.x());
  putdouble(out, t.q.y());
  putdouble(out, t.q.z());
  putdouble(out, t.q.w());
  if (with_dt) putdouble(out, t.dt);
  return out;
}

}  // namespace

const std::error_category& vrpn_category() {
  static const Category c;
  return c;
}

std::array<uint8_t, kCookieSize> make_cookie() {
  std::array<uint8_t, kCookieSize> c{};
  constexpr std::string_view text = "vrpn: ver. 07.38  0";
  std::copy(text.begin(), text.end(), c.begin());
  return c;
}

std::error_code check_cookie(std::span<const uint8_t> cookie) {
  if (cookie.size() < kCookieSize) return Errc::kBadCookie;
  if (!std::equal(kCookiePrefix.begin(), kCookiePrefix.end(), cookie.begin())) return Errc::kBadCookie;
  const auto* v = cookie.data() + kCookiePrefix.size();
  auto digit = [](uint8_t c) { return c >= '0' && c <= '9'; };
  if (!digit(v[0]) || !digit(v[1]) || v[2] != '.' || !digit(v[3]) || !digit(v[4])) return Errc::kBadCookie;
  if (v[0] != '0' || v[1] != '7') return Errc::kUnsupportedVersion;
  return {};
}

Header read_header(std::span<const uint8_t> b) {
  Header h;
  h.length = be32(b.data());
  h.sec = be32(b.data() + 4);
  h.usec = be32(b.data() + 8);
  h.sender = static_cast<int32_t>(be32(b.data() + 12));
  h.type = static_cast<int32_t>(be32(b.data() + 16));
  h.seq = be32(b.data() + 20);
  return h;
}

std::error_code check_length(uint32_t length) {
  if (length < kHeaderSize) return Errc::kLengthTooSmall;
  if (length > kMaxLength) return Errc::kLengthTooLarge;
  return {};
}

void append_message(std::vector<uint8_t>& out, uint32_t sec, uint32_t usec, int32_t sender, int32_t type,
                    uint32_t seq, std::span<const uint8_t> payload) {
  put32(out, static_cast<uint32_t>(kHeaderSize + payload.size()));
  put32(out, sec);
  put32(out, usec);
  put32(out, static_cast<uint32_t>(sender));
  put32(out, static_cast<uint32_t>(type));
  put32(out, seq);
  out.insert(out.end(), payload.begin(), payload.end());
  out.resize(out.size() + padded(payload.size()) - payload.size(), 0);
}

std::vector<uint8_t> description_payload(std::string_view name) {
  std::vector<uint8_t> out;
  out.reserve(4 + name.size() + 1);  // one allocation; also keeps GCC 12's -Wstringop-overflow quiet on ARM
  put32(out, static_cast<uint32_t>(name.size() + 1));
  out.insert(out.end(), name.begin(), name.end());
  out.push_back(0);
  return out;
}

std::optional<std::string> parse_description(std::span<const uint8_t> p) {
  if (p.size() < 5) return std::nullopt;
  const uint32_t n = be32(p.data());
  if (n == 0 || n > p.size() - 4 || p[4 + n - 1] != 0) return std::nullopt;
  return std::string(reinterpret_cast<const char*>(p.data() + 4), n - 1);
}

std::vector<uint8_t> udp_description_payload(std::string_view address) {
  std::vector<uint8_t> out(address.begin(), address.end());
  out.push_back(0);
  return out;
}

std::optional<std::string> parse_udp_description(std::span<const uint8_t> p) {
  const auto nul = std::find(p.begin(), p.end(), uint8_t{0});
  if (nul == p.end() || nul == p.begin()) return std::nullopt;
  return std::string(p.begin(), nul);
}

std::optional<TrackerPayload> parse_pos_quat(std::span<const uint8_t> p) { return parse_tracker(p, false); }
std::optional<TrackerPayload> parse_velocity(std::span<const uint8_t> p) { return parse_tracker(p, true); }
std::vector<uint8_t> pos_quat_payload(const TrackerPayload& p) { return tracker_payload(p, false); }
std::vector<uint8_t> velocity_payload(const TrackerPayload& p) { return tracker_payload(p, true); }

StreamDecoder::Result StreamDecoder::feed(std::span<const uint8_t> input) {
  Result r;
  if (failed_) {
    r.status = Status::kInvalid;
    r.error = failed_;
    return r;
  }
  if (begin_ > 0 && !input.empty()) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  const size_t n = std::min(input.size(), buf_.size() - end_);
  std::memcpy(buf_.data() + end_, input.data(), n);
  end_ += n;
  r.consumed = n;
  const std::span<const uint8_t> avail(buf_.data() + begin_, end_ - begin_);
  if (!cookie_done_) {
    if (avail.size() < kCookieSize) return r;
    if (const auto ec = check_cookie(avail.first(kCookieSize))) {
      failed_ = ec;
      r.status = Status::kInvalid;
      r.error = ec;
      return r;
    }
    cookie_done_ = true;
    begin_ += kCookieSize;
    r.status = Status::kCookie;
    return r;
  }
  if (avail.size() < kHeaderSize) return r;
  const Header h = read_header(avail);
  if (const auto ec = check_length(h.length)) {
    failed_ = ec;
    r.status = Status::kInvalid;
    r.error = ec;
    return r;
  }
  if (avail.size() < h.wire_size()) return r;
  header_ = h;
  payload_ = avail.subspan(kHeaderSize, h.payload_size());
  begin_ += h.wire_size();
  r.status = Status::kMessage;
  return r;
}

}  // namespace alight::protocol::vrpn
