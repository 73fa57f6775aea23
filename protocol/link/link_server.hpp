#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "common/clock.hpp"
#include "common/log_limiter.hpp"
#include "protocol/link/connection.hpp"
#include "protocol/link/link_params.hpp"

namespace alight::protocol {

using SessionId = uint64_t;

// The ground station's TCP server (server + session manager; the handler that
// turns frames into answers lives elsewhere and knows nothing of sockets). Several drones (and
// consoles) may be connected; one that misbehaves is dropped and the others go on.
// Runs on one io_context thread; post() may be called from any thread.
//
// A flood of connections costs a bounded amount: at most max_sessions at once (more are
// refused), of which at most max_unproven_sessions may still be short of their Hello or of
// the key's proof (a newer one makes the oldest go), each with a small decoder buffer until
// a frame announces more; out of file descriptors, the accept waits before trying again.
class LinkServer {
 public:
  struct Handlers {
    std::function<void(SessionId, const Hello&)> on_connected;  // after the peer's Hello
    std::function<void(SessionId, Message&&)> on_message;
    // Every session's end, those never ready included (a peer that did not prove the key).
    std::function<void(SessionId, const std::string& reason)> on_disconnected;
    std::function<void(SessionId, bool sent, const Message&)> on_traffic;  // Connection's; optional
  };

  LinkServer(boost::asio::io_context& io, ServerParams params, const common::Clock& clock, Hello our_hello,
             Handlers handlers);

  // Binds and listens; the error names what failed (address in use, ...).
  std::error_code start();
  void stop();
  // Every connection from here on signs and verifies with this key (protocol/auth.hpp).
  void set_key(const auth::Key& key) { key_ = key; }

  // On the io thread: send to one session (no-op when it is gone).
  void send(SessionId id, const Message& m);
  void close(SessionId id, const std::string& reason);
  // From any thread.
  void post(SessionId id, Message m);

  uint16_t port() const { return bound_port_; }
  size_t session_count() const { return sessions_.size(); }
  std::shared_ptr<Connection> session(SessionId id) const;
  uint64_t accepted() const { return accepted_; }

 private:
  void accept_next();
  void on_accept(const boost::system::error_code& ec, boost::asio::ip::tcp::socket socket);
  // Makes room for one more unproven connection: the oldest unproven one goes.
  void evict_unproven();

  boost::asio::io_context& io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  ServerParams params_;
  const common::Clock& clock_;
  Hello our_hello_;
  Handlers handlers_;
  std::map<SessionId, std::shared_ptr<Connection>> sessions_;
  SessionId next_id_ = 1;
  uint16_t bound_port_ = 0;
  uint64_t accepted_ = 0;
  std::optional<auth::Key> key_;
  // Out of file descriptors: accepting again at once would spin; wait a little first.
  boost::asio::steady_timer accept_backoff_;
  common::LogLimiter accept_log_, reject_log_, unready_log_;
};

}  // namespace alight::protocol
