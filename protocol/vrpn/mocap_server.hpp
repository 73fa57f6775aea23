#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "protocol/vrpn/wire.hpp"

namespace alight::protocol::vrpn {

struct MocapServerParams {
  std::string bind_address = "127.0.0.1";
  uint16_t port = kDefaultPort;  // TCP connections and UDP connection requests; 0: any free port
  std::vector<std::string> trackers;
  uint32_t max_queued_bytes = 1u << 20;  // a TCP client that stops reading is dropped past this
};

// A VRPN-compatible tracker server: what the simulator's mocap is and what the client tests
// talk to. It accepts TCP clients on its port, and UDP-mode clients through their connection
// request datagram on the same port (it connects back and then sends tracker data to the UDP
// port they describe). It describes its senders and types, answers pings with pongs, and sends
// every report to every client, as the real server does. Runs on one io_context thread;
// publish() may be called from any thread.
class MocapServer {
 public:
  MocapServer(boost::asio::io_context& io, MocapServerParams params);
  ~MocapServer();

  std::error_code start();
  void stop();

  // A report of one tracker sensor: position (m) and orientation in the server's frame, an
  // optional velocity (m/s), and the server's time stamp (s since its epoch).
  void publish(const std::string& tracker, int32_t sensor, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
               std::optional<Eigen::Vector3d> velocity, double time_s);

  uint16_t port() const { return port_; }
  // Clients past the handshake, which the next report reaches; from any thread.
  size_t ready_clients() const { return ready_clients_.load(); }
  uint64_t reports_sent() const { return reports_sent_; }

 private:
  struct Peer;
  void accept_next();
  void receive_lob();
  void start_peer(boost::asio::ip::tcp::socket socket);
  void read_peer(const std::shared_ptr<Peer>& p);
  void on_peer_message(const std::shared_ptr<Peer>& p, const Header& h, std::span<const uint8_t> payload);
  void send_tcp(const std::shared_ptr<Peer>& p, std::vector<uint8_t> bytes);
  void write_peer(const std::shared_ptr<Peer>& p);
  void drop_peer(const std::shared_ptr<Peer>& p, const std::string& reason);
  void send_reports(const std::string& tracker, const std::vector<uint8_t>& pos, const std::vector<uint8_t>* vel,
                    uint32_t sec, uint32_t usec);

  boost::asio::io_context& io_;
  MocapServerParams params_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::ip::udp::socket udp_;  // bound to our port: connection requests in, data out
  std::vector<uint8_t> lob_buf_ = std::vector<uint8_t>(1024);
  boost::asio::ip::udp::endpoint lob_from_;
  std::list<std::shared_ptr<Peer>> peers_;
  uint16_t port_ = 0;
  uint64_t reports_sent_ = 0;
  std::atomic<size_t> ready_clients_ = 0;
  bool running_ = false;
};

}  // namespace alight::protocol::vrpn
