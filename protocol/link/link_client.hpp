#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/backoff.hpp"
#include "common/clock.hpp"
#include "protocol/link/connection.hpp"
#include "protocol/link/link_params.hpp"

namespace alight::protocol {

// The drone's end of the link: connects to the ground station and reconnects on its own after
// any loss, with a delay that doubles from reconnect_min_s up to reconnect_max_s and is reset
// by a connection that reached Hello. Runs on one io_context thread; post() may be called from
// any thread. Messages posted while not connected are dropped and counted: there is nobody to
// give them to, and a stale image or telemetry is worth nothing later.
class LinkClient {
 public:
  struct Handlers {
    std::function<void(const Hello&)> on_connected;
    std::function<void(Message&&)> on_message;
    std::function<void(const std::string& reason)> on_disconnected;
    std::function<void(bool sent, const Message&)> on_traffic;  // Connection's; optional
  };

  LinkClient(boost::asio::io_context& io, ClientParams params, const common::Clock& clock, Hello our_hello,
             Handlers handlers);

  void start();
  void stop();
  // Every connection from here on signs and verifies with this key (protocol/auth.hpp).
  void set_key(const auth::Key& key) { key_ = key; }

  void send(const Message& m);  // io thread
  void post(Message m);         // any thread

  bool connected() const { return connected_; }
  uint64_t connects() const { return connects_; }
  uint64_t dropped_while_disconnected() const { return dropped_disconnected_; }
  // Stats of the current connection (null when none).
  std::shared_ptr<const Connection> connection() const { return conn_; }

 private:
  void connect();
  void schedule_reconnect();

  boost::asio::io_context& io_;
  ClientParams params_;
  const common::Clock& clock_;
  Hello our_hello_;
  Handlers handlers_;
  boost::asio::ip::tcp::endpoint endpoint_;
  boost::asio::steady_timer retry_timer_;
  std::shared_ptr<boost::asio::ip::tcp::socket> connecting_;
  std::shared_ptr<Connection> conn_;
  common::Backoff backoff_;
  bool running_ = false;
  std::atomic<bool> connected_{false};
  std::atomic<uint64_t> connects_{0};
  std::atomic<uint64_t> dropped_disconnected_{0};
  std::optional<auth::Key> key_;
};

}  // namespace alight::protocol
