#pragma once

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "common/log_limiter.hpp"
#include "protocol/auth.hpp"
#include "protocol/clock_sync.hpp"
#include "protocol/frame.hpp"
#include "protocol/link/link_params.hpp"
#include "protocol/messages.hpp"

namespace alight::protocol {

struct ConnectionStats {
  std::atomic<uint64_t> frames_in{0};
  std::atomic<uint64_t> frames_out{0};
  std::atomic<uint64_t> bytes_in{0};
  std::atomic<uint64_t> bytes_out{0};
  std::atomic<uint64_t> images_replaced{0};    // latest-wins: an unsent image overwritten by a newer one
  std::atomic<uint64_t> messages_rejected{0};  // well-framed but malformed payloads
  // With a key: frames dropped unverified, by why (auth::Verdict).
  std::atomic<uint64_t> auth_unsigned{0};
  std::atomic<uint64_t> auth_bad_signature{0};
  std::atomic<uint64_t> auth_replayed{0};
  std::atomic<int64_t> last_rtt_ns{0};
  std::atomic<int64_t> clock_offset_ns{0};     // peer clock minus ours, from ClockSync
};

// One established TCP connection speaking alight's framing, on one io_context thread.
//  - Sends our Hello first and expects the peer's Hello as its first message.
//  - Heartbeats every heartbeat_period_s; a peer from which no valid frame arrives for
//    peer_timeout_s is closed.
//  - Writes: never-dropped messages go first; images are latest-wins, with at most one waiting
//    behind the write in flight, so latency cannot build up on a slow link.
//  - A framing error (garbage, bad CRC, ...) closes the connection: a TCP peer that sends one
//    does not speak this protocol. A well-framed message with a malformed payload, or one that
//    does not verify, is rejected, counted and logged (at most once a second), and the
//    connection goes on, unless such frames keep coming (LinkTiming::max_rejected_per_s).
//  - On a signed link a frame is verified before its payload is decoded, and a peer that has
//    not proved the key within hello_timeout_s is closed.
// All member functions run on the io_context's thread except post(), which any thread may call.
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  struct Handlers {
    // The peer's Hello arrived and, on a signed link, the peer has proved the key on this
    // connection: a frame of it verified under the nonce we sent here. A Hello alone proves
    // nothing, since it is signed under the all-zero nonce and would verify again anywhere.
    std::function<void(const Hello&)> on_hello;
    std::function<void(Message&&)> on_message;              // any message after Hello but heartbeats
    std::function<void(const std::string& reason)> on_closed;  // once, whatever closed it
    // Every message this connection sends (when it is handed to send) and every valid one it
    // receives, heartbeats and Hellos included: the flight recorder's view. Optional.
    std::function<void(bool sent, const Message&)> on_traffic;
  };

  Connection(boost::asio::ip::tcp::socket socket, const LinkTiming& timing, const common::Clock& clock,
             Hello our_hello, std::string name);

  // Signs everything this connection sends and drops whatever it receives that does not verify
  // (protocol/auth.hpp). Before start().
  void set_key(const auth::Key& key);
  // The limiter of this connection's rejection warnings; a server shares one among its
  // sessions, so that a peer reconnecting again and again floods the log no more than one
  // connection does. Before start(); it must outlive the connection's handlers.
  void set_reject_log(common::LogLimiter* limiter) { reject_log_ = limiter; }
  bool signed_link() const { return key_.has_value(); }
  void start(Handlers handlers);
  void send(const Message& m);
  void post(Message m);
  void close(const std::string& reason);

  bool open() const { return open_; }
  bool hello_received() const { return peer_hello_.has_value(); }
  // The peer is who it says: its Hello is in and, signed, it has proved the key here.
  bool ready() const { return ready_; }
  const std::optional<Hello>& peer_hello() const { return peer_hello_; }
  const ConnectionStats& stats() const { return stats_; }
  const ClockSync& clock_sync() const { return sync_; }
  const std::string& name() const { return name_; }

 private:
  void read_more();
  void on_bytes(std::span<const uint8_t> bytes);
  void on_frame(const FrameView& f);
  // A frame dropped unverified or malformed: counted, logged at most once a second, and past
  // max_rejected_per_s the connection is closed. False when it was.
  bool reject(std::atomic<uint64_t>& counter, const std::string& what);
  void become_ready();
  void write_more();
  void heartbeat_tick();
  void arm_deadline();
  void on_deadline();
  int64_t now_ns() const { return clock_.now().count(); }

  boost::asio::ip::tcp::socket socket_;
  boost::asio::steady_timer heartbeat_timer_;
  boost::asio::steady_timer deadline_timer_;
  LinkTiming timing_;
  const common::Clock& clock_;
  Hello our_hello_;
  std::string name_;
  Handlers handlers_;
  bool open_ = false;

  FrameDecoder decoder_;
  std::vector<uint8_t> read_buf_;
  int64_t last_rx_ns_ = 0;
  std::optional<Hello> peer_hello_;
  ClockSync sync_;

  // Messages waiting to be written, as payloads: each is framed (and signed) only when it goes
  // into the write, so that sequence numbers and signing counters leave in the order they are
  // sent even when a never-dropped message overtakes a waiting image.
  struct Outgoing {
    uint8_t type = 0;
    std::vector<uint8_t> payload;
  };
  void frame_into(const Outgoing& o, std::vector<uint8_t>& out);
  std::deque<Outgoing> reliable_;  // in order
  size_t reliable_bytes_ = 0;
  std::optional<Outgoing> image_;
  std::vector<uint8_t> in_flight_;
  bool writing_ = false;
  uint32_t next_seq_ = 0;
  std::optional<auth::Key> key_;
  uint64_t send_counter_ = 0;
  uint64_t receive_counter_ = 0;  // the newest verified counter of the peer
  bool ready_ = false;
  int64_t opened_ns_ = 0;
  common::LogLimiter own_reject_log_;
  common::LogLimiter* reject_log_ = &own_reject_log_;
  int64_t reject_window_ns_ = 0;  // start of the current second of rejections
  uint32_t rejects_in_window_ = 0;
  ConnectionStats stats_;
};

}  // namespace alight::protocol
