#include "protocol/link/connection.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>

#include "protocol/codec.hpp"
#include "protocol/errors.hpp"

namespace alight::protocol {

namespace asio = boost::asio;

Connection::Connection(asio::ip::tcp::socket socket, const LinkTiming& timing, const common::Clock& clock,
                       Hello our_hello, std::string name)
    : socket_(std::move(socket)),
      heartbeat_timer_(socket_.get_executor()),
      deadline_timer_(socket_.get_executor()),
      timing_(timing),
      clock_(clock),
      our_hello_(std::move(our_hello)),
      name_(std::move(name)),
      read_buf_(64 * 1024) {}

void Connection::set_key(const auth::Key& key) {
  key_ = key;
  our_hello_.session_nonce = auth::random_nonce();
}

void Connection::start(Handlers handlers) {
  handlers_ = std::move(handlers);
  open_ = true;
  boost::system::error_code ec;
  socket_.set_option(asio::ip::tcp::no_delay(true), ec);
  last_rx_ns_ = opened_ns_ = now_ns();
  reject_window_ns_ = opened_ns_;
  send(our_hello_);
  read_more();
  heartbeat_tick();
  arm_deadline();
}

void Connection::post(Message m) {
  asio::post(socket_.get_executor(), [self = shared_from_this(), m = std::move(m)] { self->send(m); });
}

void Connection::send(const Message& m) {
  if (!open_) return;
  if (handlers_.on_traffic) handlers_.on_traffic(true, m);
  Outgoing o;
  o.type = static_cast<uint8_t>(type_of(m));
  encode_payload(m, o.payload);
  if (std::holds_alternative<ImageFrame>(m)) {
    if (image_) ++stats_.images_replaced;
    image_ = std::move(o);
  } else {
    reliable_bytes_ += o.payload.size();
    reliable_.push_back(std::move(o));
    if (reliable_bytes_ > timing_.max_reliable_bytes) {
      close("peer is not reading: " + std::to_string(reliable_bytes_) + " bytes queued");
      return;
    }
  }
  write_more();
}

void Connection::frame_into(const Outgoing& o, std::vector<uint8_t>& out) {
  if (!key_) {
    append_frame(o.type, next_seq_++, o.payload, out);
    return;
  }
  // Signed for the peer's session (before its Hello, for none).
  const auth::Context c{static_cast<uint8_t>(our_hello_.role), peer_hello_ ? peer_hello_->session_nonce : auth::Nonce{}};
  auth::append_signed_frame(*key_, c, o.type, next_seq_++, o.payload, ++send_counter_, out);
}

void Connection::write_more() {
  if (writing_ || !open_) return;
  in_flight_.clear();
  if (!reliable_.empty()) {
    for (const auto& o : reliable_) frame_into(o, in_flight_);
    reliable_.clear();
    reliable_bytes_ = 0;
  } else if (image_) {
    frame_into(*image_, in_flight_);
    image_.reset();
  } else {
    return;
  }
  writing_ = true;
  asio::async_write(socket_, asio::buffer(in_flight_),
                    [self = shared_from_this()](const boost::system::error_code& ec, size_t n) {
                      self->writing_ = false;
                      if (ec) {
                        self->close("write failed: " + ec.message());
                        return;
                      }
                      self->stats_.bytes_out += n;
                      self->write_more();
                    });
}

void Connection::read_more() {
  socket_.async_read_some(asio::buffer(read_buf_),
                          [self = shared_from_this()](const boost::system::error_code& ec, size_t n) {
                            if (ec) {
                              self->close(ec == asio::error::eof ? "peer closed the connection"
                                                                 : "read failed: " + ec.message());
                              return;
                            }
                            self->stats_.bytes_in += n;
                            self->on_bytes({self->read_buf_.data(), n});
                            if (self->open_) self->read_more();
                          });
}

void Connection::on_bytes(std::span<const uint8_t> bytes) {
  while (open_) {
    const DecodeResult r = decoder_.feed(bytes);
    bytes = bytes.subspan(r.consumed);
    if (r.status == DecodeStatus::kComplete) {
      on_frame(decoder_.frame());
    } else if (r.status == DecodeStatus::kInvalid) {
      close("protocol error: " + r.error.message());
      return;
    } else if (bytes.empty()) {
      return;
    }
  }
}

bool Connection::reject(std::atomic<uint64_t>& counter, const std::string& what) {
  const uint64_t n = ++counter;
  const int64_t now = now_ns();
  if (reject_log_->allow(now)) {
    spdlog::warn("{}: {} ({} such on this connection; {} not logged since the last)", name_, what, n,
                 reject_log_->take_suppressed());
  }
  if (now - reject_window_ns_ >= 1'000'000'000) {
    reject_window_ns_ = now;
    rejects_in_window_ = 0;
  }
  if (++rejects_in_window_ > timing_.max_rejected_per_s) {
    close("more than " + std::to_string(timing_.max_rejected_per_s) + " malformed or unverified frames in a second (the last: " +
          what + ")");
    return false;
  }
  return true;
}

void Connection::become_ready() {
  if (ready_ || !peer_hello_) return;
  ready_ = true;
  if (handlers_.on_hello) handlers_.on_hello(*peer_hello_);
}

void Connection::on_frame(const FrameView& f) {
  ++stats_.frames_in;
  const auto type = static_cast<MessageType>(f.header.type);
  // Whatever comes first must be a Hello; nothing else is decoded, or verified, before it.
  if (!peer_hello_ && type != MessageType::kHello) {
    close(std::string("protocol error: first message is ") + name_of(type) + ", not Hello");
    return;
  }
  const auto describe = [&](const std::string& why) {
    return std::string("dropped a ") + name_of(type) + " message: " + why + " (seq " + std::to_string(f.header.sequence) + ")";
  };
  Message m;
  // A malformed first Hello ends the connection; anything else malformed is dropped.
  const auto decoded = [&] {
    const auto ec = decode_message(f, m);
    if (!ec) return true;
    if (!peer_hello_) {
      close("protocol error: a malformed Hello: " + ec.message());
    } else {
      reject(stats_.messages_rejected, describe(ec.message()));
    }
    return false;
  };
  if (key_) {
    // Verified before decoding, so that an unkeyed peer costs a hash per frame and no more.
    // A Hello carries its sender's role, which its signature covers: it is decoded first
    // (a few hundred bytes at most). A Hello, and a heartbeat sent before ours reached the
    // peer, are signed under the all-zero nonce: they carry nothing to act on, and prove
    // nothing either.
    uint8_t role = static_cast<uint8_t>(peer_hello_ ? peer_hello_->role : Role::kDrone);
    if (type == MessageType::kHello) {
      if (!decoded()) return;
      role = static_cast<uint8_t>(std::get<Hello>(m).role);
    }
    const bool harmless = type == MessageType::kHello || type == MessageType::kHeartbeat;
    const auth::Context contexts[] = {{role, our_hello_.session_nonce}, {role, auth::Nonce{}}};
    size_t matched = 0;
    const auto v = auth::verify(*key_, std::span(contexts, harmless ? 2 : 1), f, receive_counter_, &matched);
    if (v != auth::Verdict::kOk) {
      auto& counter = v == auth::Verdict::kUnsigned  ? stats_.auth_unsigned
                      : v == auth::Verdict::kReplayed ? stats_.auth_replayed
                                                      : stats_.auth_bad_signature;
      reject(counter, describe(auth::name_of(v)));
      return;
    }
    if (type != MessageType::kHello && !decoded()) return;
    if (matched == 0 && peer_hello_) become_ready();
  } else {
    // A signature we cannot check is no signature: taking the frame would let anyone who
    // strips or forges one in.
    if ((f.header.flags & kFlagAuthTrailer) != 0) {
      if (!peer_hello_) {
        close("the peer signs its messages and we have no key to check them: give --key FILE (the peer's key)");
        return;
      }
      reject(stats_.auth_unsigned, describe("signed, and we have no key to check it"));
      return;
    }
    if (!decoded()) return;
  }
  last_rx_ns_ = now_ns();
  if (handlers_.on_traffic) handlers_.on_traffic(false, m);
  if (!peer_hello_) {
    const auto& hello = std::get<Hello>(m);
    if (hello.protocol_version != kProtocolVersion) {
      close("peer speaks protocol version " + std::to_string(hello.protocol_version) + ", we speak " +
            std::to_string(kProtocolVersion));
      return;
    }
    peer_hello_ = hello;
    // Signed under the peer's nonce, now known: our proof to it, sent at once rather than at
    // the next heartbeat.
    send(sync_.make_heartbeat(now_ns()));
    return;
  }
  // Unsigned, a peer counts once it has sent one good frame after its Hello (our heartbeat's
  // answer, at once): a stream of a Hello and junk never does.
  if (!key_) become_ready();
  if (const auto* hb = std::get_if<Heartbeat>(&m)) {
    if (sync_.on_heartbeat(*hb, last_rx_ns_)) {
      stats_.last_rtt_ns = sync_.last_rtt_ns();
      stats_.clock_offset_ns = sync_.offset_ns();
    }
    return;
  }
  if (std::holds_alternative<Hello>(m)) {
    reject(stats_.messages_rejected, describe("a second Hello"));
    return;
  }
  // Only a peer that has proved itself is heard.
  if (ready_ && handlers_.on_message) handlers_.on_message(std::move(m));
}

void Connection::heartbeat_tick() {
  if (!open_) return;
  send(sync_.make_heartbeat(now_ns()));
  heartbeat_timer_.expires_after(common::from_seconds(timing_.heartbeat_period_s));
  heartbeat_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    if (!ec) self->heartbeat_tick();
  });
}

void Connection::arm_deadline() {
  int64_t due = last_rx_ns_ + common::from_seconds(timing_.peer_timeout_s).count();
  if (!ready_) due = std::min(due, opened_ns_ + common::from_seconds(timing_.hello_timeout_s).count());
  deadline_timer_.expires_after(common::Nanos(std::max<int64_t>(0, due - now_ns())));
  deadline_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    if (!ec) self->on_deadline();
  });
}

void Connection::on_deadline() {
  if (!open_) return;
  if (!ready_ && now_ns() - opened_ns_ >= common::from_seconds(timing_.hello_timeout_s).count()) {
    close(!peer_hello_ ? "no Hello within " + std::to_string(timing_.hello_timeout_s) + " s"
                       : "the peer did not prove the key on this connection within " +
                             std::to_string(timing_.hello_timeout_s) + " s (a replayed Hello?)");
    return;
  }
  const int64_t silent = now_ns() - last_rx_ns_;
  if (silent >= common::from_seconds(timing_.peer_timeout_s).count()) {
    close("peer silent for " + std::to_string(silent / 1000000) + " ms");
    return;
  }
  arm_deadline();
}

void Connection::close(const std::string& reason) {
  if (!open_) return;
  open_ = false;
  heartbeat_timer_.cancel();
  deadline_timer_.cancel();
  boost::system::error_code ec;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ec);
  socket_.close(ec);
  reliable_.clear();
  image_.reset();
  if (handlers_.on_closed) handlers_.on_closed(reason);
}

}  // namespace alight::protocol
