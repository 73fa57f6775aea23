#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/backoff.hpp"
#include "common/clock.hpp"
#include "common/log_limiter.hpp"
#include "protocol/vrpn/client_session.hpp"
#include "protocol/vrpn/mocap_types.hpp"

namespace alight::protocol::vrpn {

enum class TransportMode {
  kTcp,  // one TCP connection to the server's port carries everything
  kUdp,  // VRPN's default: a UDP request, the server connects back, tracker data in datagrams
};

struct MocapClientParams {
  std::string server_address = "127.0.0.1";  // numeric
  uint16_t server_port = kDefaultPort;
  TransportMode mode = TransportMode::kTcp;
  std::vector<BodySpec> bodies;
  AxisTransform axes;
  double stale_after_s = 0.2;    // a body with no report for this long is stale
  double silence_timeout_s = 2;  // no message at all for this long: reconnect
  double reconnect_min_s = 0.1;
  double reconnect_max_s = 2.0;
  double lob_retry_s = 0.5;      // UDP mode: how often the connection request is repeated
  double velocity_tau_s = 0.05;
};

// A VRPN tracker client on Boost.Asio. It runs on one io_context thread; latest(), stale()
// and the counters may be read from any thread. Poses are handed to the callback on the io
// thread as they arrive, in our world frame, stamped with our receive time.
class MocapClient {
 public:
  using PoseHandler = std::function<void(const BodyPose&)>;

  MocapClient(boost::asio::io_context& io, MocapClientParams params, const common::Clock& clock,
              PoseHandler on_pose = {});
  ~MocapClient();

  void start();
  void stop();

  std::optional<BodyPose> latest(size_t body) const;
  // True when the body has never reported or its last report is older than stale_after_s.
  bool stale(size_t body, int64_t now_ns) const;
  bool connected() const { return connected_; }
  uint64_t connects() const { return connects_; }
  // UDP mode: connections to our listener from another host than the server, closed; and
  // datagrams from another address than the server's UDP description, ignored.
  uint64_t foreign_connects() const { return foreign_connects_; }
  uint64_t foreign_datagrams() const { return foreign_datagrams_; }
  ClientSessionStats stats() const;
  const MocapClientParams& params() const { return params_; }

 private:
  void connect();
  void start_lob();
  void accept_connect_back(uint64_t gen);
  void note_udp_description(const Header& h, std::span<const uint8_t> payload);
  void send_lob();
  void on_connected(boost::asio::ip::tcp::socket socket);
  void read_tcp(uint64_t gen);
  void read_udp(uint64_t gen);
  void on_message(const Header& h, std::span<const uint8_t> payload);
  void watch(uint64_t gen);
  void drop(const std::string& reason);
  void schedule_reconnect();
  int64_t now_ns() const { return clock_.now().count(); }

  boost::asio::io_context& io_;
  MocapClientParams params_;
  const common::Clock& clock_;
  PoseHandler on_pose_;
  boost::asio::ip::tcp::endpoint server_;

  boost::asio::ip::tcp::socket tcp_;
  boost::asio::ip::tcp::acceptor acceptor_;  // UDP mode: the server connects back here
  boost::asio::ip::udp::socket lob_;         // UDP mode: sends the connection request
  boost::asio::ip::udp::socket data_;        // UDP mode: receives tracker datagrams
  boost::asio::steady_timer retry_timer_;
  boost::asio::steady_timer lob_timer_;
  boost::asio::steady_timer watch_timer_;
  std::vector<uint8_t> tcp_buf_ = std::vector<uint8_t>(16384);
  std::vector<uint8_t> udp_buf_ = std::vector<uint8_t>(65536);
  std::string lob_request_;
  StreamDecoder decoder_;
  uint64_t gen_ = 0;  // connection attempt number: completions of an older one are ignored
  bool running_ = false;
  common::Backoff backoff_;
  int64_t last_message_ns_ = 0;
  std::vector<bool> was_stale_;

  mutable std::mutex mu_;  // guards session_ and latest_
  ClientSession session_;
  std::vector<std::optional<BodyPose>> latest_;
  std::atomic<bool> connected_{false};
  std::atomic<uint64_t> connects_{0};
  std::atomic<uint64_t> foreign_connects_{0};
  std::atomic<uint64_t> foreign_datagrams_{0};
  // UDP mode: the address of the server's UDP description (on TCP), which its datagrams come
  // from. Not the port: the real server sends them from another socket than the one it
  // describes, on a port of the system's choosing.
  std::optional<boost::asio::ip::address> server_datagrams_;
  // One each, so that a burst of one kind does not hide the first of another.
  common::LogLimiter rejected_log_, foreign_connect_log_, foreign_datagram_log_;
};

}  // namespace alight::protocol::vrpn
