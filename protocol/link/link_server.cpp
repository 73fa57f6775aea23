#include "protocol/link/link_server.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <cerrno>

namespace alight::protocol {

namespace asio = boost::asio;

LinkServer::LinkServer(asio::io_context& io, ServerParams params, const common::Clock& clock, Hello our_hello,
                       Handlers handlers)
    : io_(io),
      acceptor_(io),
      params_(std::move(params)),
      clock_(clock),
      our_hello_(std::move(our_hello)),
      handlers_(std::move(handlers)),
      accept_backoff_(io) {}

std::error_code LinkServer::start() {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(params_.bind_address, ec);
  if (ec) return ec;
  const asio::ip::tcp::endpoint endpoint(address, params_.port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    acceptor_.close();
    return ec;
  }
  bound_port_ = acceptor_.local_endpoint().port();
  spdlog::info("link: listening on {}:{}", params_.bind_address, bound_port_);
  accept_next();
  return {};
}

void LinkServer::stop() {
  boost::system::error_code ec;
  acceptor_.close(ec);
  accept_backoff_.cancel();
  // close() calls on_closed, which erases from sessions_: iterate over a copy.
  auto sessions = sessions_;
  for (auto& [id, conn] : sessions) conn->close("server stopping");
  sessions_.clear();
}

void LinkServer::accept_next() {
  acceptor_.async_accept(
      [this](const boost::system::error_code& ec, asio::ip::tcp::socket socket) { on_accept(ec, std::move(socket)); });
}

void LinkServer::evict_unproven() {
  size_t unproven = 0;
  std::shared_ptr<Connection> oldest;
  for (const auto& [id, conn] : sessions_) {
    if (conn->ready()) continue;
    ++unproven;
    if (!oldest) oldest = conn;  // ids grow with time: the first is the oldest
  }
  if (oldest && unproven >= params_.max_unproven_sessions) {
    oldest->close("dropped for a newer connection: " + std::to_string(unproven) +
                  " connections had not yet proved themselves (link.max_unproven_sessions)");
  }
}

void LinkServer::on_accept(const boost::system::error_code& ec, asio::ip::tcp::socket socket) {
  if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
  const int64_t now = clock_.now().count();
  if (ec) {
    if (accept_log_.allow(now)) {
      spdlog::warn("link: accept failed: {} ({} more not logged); waiting before the next", ec.message(),
                   accept_log_.take_suppressed());
    }
    // Out of descriptors the pending connection stays queued, so an immediate retry fails
    // again at once: that loop would take a whole core.
    const bool no_descriptors = ec == asio::error::no_descriptors || ec.value() == ENFILE;
    accept_backoff_.expires_after(std::chrono::milliseconds(no_descriptors ? 100 : 10));
    accept_backoff_.async_wait([this](const boost::system::error_code& tec) {
      if (!tec) accept_next();
    });
    return;
  }
  if (sessions_.size() >= params_.max_sessions) {
    if (accept_log_.allow(now)) {
      spdlog::warn("link: refused a connection: {} sessions already (link.max_sessions; {} more not logged)", sessions_.size(),
                   accept_log_.take_suppressed());
    }
    boost::system::error_code ignored;
    socket.close(ignored);
    accept_next();
    return;
  }
  evict_unproven();
  const SessionId id = next_id_++;
  ++accepted_;
  boost::system::error_code rec;
  const auto remote = socket.remote_endpoint(rec);
  const std::string name = "session " + std::to_string(id) + " (" +
                           (rec ? std::string("?") : remote.address().to_string() + ":" + std::to_string(remote.port())) + ")";
  auto conn = std::make_shared<Connection>(std::move(socket), params_, clock_, our_hello_, name);
  if (key_) conn->set_key(*key_);
  conn->set_reject_log(&reject_log_);
  sessions_[id] = conn;
  spdlog::debug("link: {} connected", name);
  Connection::Handlers h;
  h.on_hello = [this, id, name](const Hello& hello) {
    spdlog::info("link: {} is ready", name);
    if (handlers_.on_connected) handlers_.on_connected(id, hello);
  };
  if (handlers_.on_traffic) {
    h.on_traffic = [this, id](bool sent, const Message& m) { handlers_.on_traffic(id, sent, m); };
  }
  h.on_message = [this, id](Message&& m) {
    if (handlers_.on_message) handlers_.on_message(id, std::move(m));
  };
  h.on_closed = [this, id, name](const std::string& reason) {
    const auto it = sessions_.find(id);
    const bool was_ready = it != sessions_.end() && it->second->ready();
    if (was_ready) {
      spdlog::info("link: {} dropped: {}", name, reason);
    } else if (unready_log_.allow(clock_.now().count())) {
      spdlog::warn("link: {} dropped before it was ready: {} ({} more such not logged)", name, reason,
                   unready_log_.take_suppressed());
    }
    sessions_.erase(id);
    if (handlers_.on_disconnected) handlers_.on_disconnected(id, reason);
  };
  conn->start(std::move(h));
  accept_next();
}

void LinkServer::send(SessionId id, const Message& m) {
  const auto it = sessions_.find(id);
  if (it != sessions_.end()) it->second->send(m);
}

void LinkServer::close(SessionId id, const std::string& reason) {
  if (const auto it = sessions_.find(id); it != sessions_.end()) {
    const auto conn = it->second;  // close() erases it from the map
    conn->close(reason);
  }
}

void LinkServer::post(SessionId id, Message m) {
  asio::post(io_, [this, id, m = std::move(m)] { send(id, m); });
}

std::shared_ptr<Connection> LinkServer::session(SessionId id) const {
  const auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second;
}

}  // namespace alight::protocol
