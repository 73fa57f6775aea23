#include "protocol/link/link_client.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/post.hpp>
#include <stdexcept>

namespace alight::protocol {

namespace asio = boost::asio;

LinkClient::LinkClient(asio::io_context& io, ClientParams params, const common::Clock& clock, Hello our_hello,
                       Handlers handlers)
    : io_(io),
      params_(std::move(params)),
      clock_(clock),
      our_hello_(std::move(our_hello)),
      handlers_(std::move(handlers)),
      retry_timer_(io),
      backoff_(params_.reconnect_min_s, params_.reconnect_max_s) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(params_.host, ec);
  if (ec) throw std::invalid_argument("link.host '" + params_.host + "' is not a numeric address");
  endpoint_ = asio::ip::tcp::endpoint(address, params_.port);
}

void LinkClient::start() {
  running_ = true;
  connect();
}

void LinkClient::stop() {
  running_ = false;
  retry_timer_.cancel();
  if (connecting_) {
    boost::system::error_code ec;
    connecting_->close(ec);
  }
  if (conn_) conn_->close("client stopping");
}

void LinkClient::connect() {
  if (!running_) return;
  connecting_ = std::make_shared<asio::ip::tcp::socket>(io_);
  connecting_->async_connect(endpoint_, [this, sock = connecting_](const boost::system::error_code& ec) {
    if (sock != connecting_) return;
    connecting_.reset();
    if (!running_) return;
    if (ec) {
      spdlog::debug("link: connect to {}:{} failed: {}", params_.host, params_.port, ec.message());
      schedule_reconnect();
      return;
    }
    auto conn = std::make_shared<Connection>(std::move(*sock), params_, clock_, our_hello_,
                                             "ground station " + params_.host + ":" + std::to_string(params_.port));
    if (key_) conn->set_key(*key_);
    conn_ = conn;
    Connection::Handlers h;
    h.on_hello = [this](const Hello& hello) {
      // Counted before the flag is raised, so whoever sees connected() also sees the count.
      ++connects_;
      connected_ = true;
      backoff_.reset();
      spdlog::info("link: connected to {}:{} ({})", params_.host, params_.port, hello.software);
      if (handlers_.on_connected) handlers_.on_connected(hello);
    };
    h.on_traffic = handlers_.on_traffic;
    h.on_message = [this](Message&& m) {
      if (handlers_.on_message) handlers_.on_message(std::move(m));
    };
    // A raw pointer, for identity only: the connection owns this handler, and a shared_ptr to
    // itself here would keep every closed connection (and its 2 MiB decoder) alive forever.
    h.on_closed = [this, raw = conn.get()](const std::string& reason) {
      const bool was_connected = connected_.exchange(false);
      if (conn_.get() == raw) conn_.reset();
      spdlog::warn("link: connection to {}:{} lost: {}", params_.host, params_.port, reason);
      if (was_connected && handlers_.on_disconnected) handlers_.on_disconnected(reason);
      schedule_reconnect();
    };
    conn->start(std::move(h));
  });
}

void LinkClient::schedule_reconnect() {
  if (!running_) return;
  retry_timer_.expires_after(common::from_seconds(backoff_.next_s()));
  retry_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) connect();
  });
}

void LinkClient::send(const Message& m) {
  if (conn_ && connected_) {
    conn_->send(m);
  } else {
    ++dropped_disconnected_;
  }
}

void LinkClient::post(Message m) {
  asio::post(io_, [this, m = std::move(m)] { send(m); });
}

}  // namespace alight::protocol
