#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "common/clock.hpp"
#include "protocol/link/connection.hpp"
#include "protocol/link/link_params.hpp"

namespace alight::protocol {

using SessionId = uint64_t;

// The ground station's TCP server (STYLE item 9: server + session manager; the handler that
// turns frames into answers lives elsewhere and knows nothing of sockets). Several drones (and
// consoles) may be connected; one that misbehaves is dropped and the others go on.
// Runs on one io_context thread; post() may be called from any thread.
class LinkServer {
 public:
  struct Handlers {
    std::function<void(SessionId, const Hello&)> on_connected;  // after the peer's Hello
    std::function<void(SessionId, Message&&)> on_message;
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
  // From any thread.
  void post(SessionId id, Message m);

  uint16_t port() const { return bound_port_; }
  size_t session_count() const { return sessions_.size(); }
  std::shared_ptr<Connection> session(SessionId id) const;
  uint64_t accepted() const { return accepted_; }

 private:
  void accept_next();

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
};

}  // namespace alight::protocol
