#include "protocol/vrpn/mocap_client.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/write.hpp>
#include <stdexcept>

namespace alight::protocol::vrpn {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;

MocapClient::MocapClient(asio::io_context& io, MocapClientParams params, const common::Clock& clock,
                         PoseHandler on_pose)
    : io_(io),
      params_(std::move(params)),
      clock_(clock),
      on_pose_(std::move(on_pose)),
      tcp_(io),
      acceptor_(io),
      lob_(io),
      data_(io),
      retry_timer_(io),
      lob_timer_(io),
      watch_timer_(io),
      backoff_(params_.reconnect_min_s, params_.reconnect_max_s),
      was_stale_(params_.bodies.size(), true),
      session_(params_.bodies, params_.axes, params_.velocity_tau_s),
      latest_(params_.bodies.size()) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(params_.server_address, ec);
  if (ec) throw std::invalid_argument("mocap server '" + params_.server_address + "' is not a numeric address");
  server_ = tcp::endpoint(address, params_.server_port);
}

MocapClient::~MocapClient() = default;

void MocapClient::start() {
  running_ = true;
  connect();
}

void MocapClient::stop() {
  running_ = false;
  ++gen_;
  boost::system::error_code ec;
  tcp_.close(ec);
  acceptor_.close(ec);
  lob_.close(ec);
  data_.close(ec);
  retry_timer_.cancel();
  lob_timer_.cancel();
  watch_timer_.cancel();
  connected_ = false;
}

void MocapClient::connect() {
  if (!running_) return;
  const uint64_t gen = ++gen_;
  decoder_ = StreamDecoder{};
  server_datagrams_.reset();
  {
    std::lock_guard lock(mu_);
    session_.reset();
  }
  if (params_.mode == TransportMode::kUdp) {
    start_lob();
    return;
  }
  tcp_ = tcp::socket(io_);
  tcp_.async_connect(server_, [this, gen](const boost::system::error_code& ec) {
    if (gen != gen_) return;
    if (ec) {
      // The real server accepts one connection per pass of its loop with a backlog of 1, so
      // a refusal is ordinary: retry with backoff.
      spdlog::debug("mocap: connect to {}:{} failed: {}", params_.server_address, params_.server_port, ec.message());
      drop("");
      return;
    }
    on_connected(std::move(tcp_));
  });
}

void MocapClient::start_lob() {
  const uint64_t gen = gen_;
  boost::system::error_code ec;
  // Our address as the server sees it: the one the route to the server leaves from.
  const udp::endpoint server_udp(server_.address(), server_.port());
  lob_ = udp::socket(io_);
  lob_.open(server_udp.protocol(), ec);
  if (!ec) lob_.connect(server_udp, ec);
  const auto local = ec ? asio::ip::address() : lob_.local_endpoint(ec).address();
  acceptor_ = tcp::acceptor(io_);
  if (!ec) acceptor_.open(server_.protocol(), ec);
  if (!ec) acceptor_.bind(tcp::endpoint(local, 0), ec);
  if (!ec) acceptor_.listen(1, ec);
  data_ = udp::socket(io_);
  if (!ec) data_.open(server_udp.protocol(), ec);
  if (!ec) data_.bind(udp::endpoint(local, 0), ec);
  if (ec) {
    spdlog::warn("mocap: cannot set up UDP mode towards {}: {}", params_.server_address, ec.message());
    drop("");
    return;
  }
  lob_request_ = local.to_string() + " " + std::to_string(acceptor_.local_endpoint().port());
  lob_request_.push_back('\0');
  accept_connect_back(gen);
  send_lob();
}

void MocapClient::accept_connect_back(uint64_t gen) {
  acceptor_.async_accept([this, gen](const boost::system::error_code& aec, tcp::socket socket) {
    if (gen != gen_) return;
    if (aec) {
      drop("accept failed: " + aec.message());
      return;
    }
    // VRPN has no authentication: the one thing that tells the server's connect-back from
    // anyone else's is where it comes from.
    boost::system::error_code rec;
    const auto from = socket.remote_endpoint(rec);
    if (rec || from.address() != server_.address()) {
      ++foreign_connects_;
      if (foreign_connect_log_.allow(now_ns())) {
        spdlog::warn("mocap: refused a connection to our VRPN listener from {}, not the server {} ({} more not logged)",
                     rec ? std::string("?") : from.address().to_string(), params_.server_address,
                     foreign_connect_log_.take_suppressed());
      }
      socket.close(rec);
      accept_connect_back(gen);
      return;
    }
    lob_timer_.cancel();
    boost::system::error_code ignored;
    acceptor_.close(ignored);
    on_connected(std::move(socket));
  });
}

void MocapClient::send_lob() {
  const uint64_t gen = gen_;
  boost::system::error_code ec;
  lob_.send(asio::buffer(lob_request_), 0, ec);
  if (ec) spdlog::debug("mocap: connection request to {} not sent: {}", params_.server_address, ec.message());
  lob_timer_.expires_after(common::from_seconds(params_.lob_retry_s));
  lob_timer_.async_wait([this, gen](const boost::system::error_code& tec) {
    if (!tec && gen == gen_) send_lob();
  });
}

void MocapClient::on_connected(tcp::socket socket) {
  const uint64_t gen = gen_;
  tcp_ = std::move(socket);
  boost::system::error_code ec;
  tcp_.set_option(tcp::no_delay(true), ec);
  std::vector<uint8_t> hello;
  const auto cookie = make_cookie();
  hello.assign(cookie.begin(), cookie.end());
  if (params_.mode == TransportMode::kUdp) {
    // Tells the server where to send the tracker datagrams: sender field = our UDP port.
    const auto local = data_.local_endpoint(ec);
    append_message(hello, 0, 0, static_cast<int32_t>(local.port()), kUdpDescription, 0,
                   udp_description_payload(local.address().to_string()));
  }
  asio::write(tcp_, asio::buffer(hello), ec);
  if (ec) {
    drop("cannot write to the server: " + ec.message());
    return;
  }
  last_message_ns_ = now_ns();
  read_tcp(gen);
  if (params_.mode == TransportMode::kUdp) read_udp(gen);
  watch(gen);
}

void MocapClient::read_tcp(uint64_t gen) {
  tcp_.async_read_some(asio::buffer(tcp_buf_), [this, gen](const boost::system::error_code& ec, size_t n) {
    if (gen != gen_) return;
    if (ec) {
      drop(ec == asio::error::eof ? "the server closed the connection" : "read failed: " + ec.message());
      return;
    }
    std::span<const uint8_t> in(tcp_buf_.data(), n);
    while (gen == gen_) {
      const auto r = decoder_.feed(in);
      in = in.subspan(r.consumed);
      if (r.status == StreamDecoder::Status::kCookie) {
        ++connects_;  // before the flag, so whoever sees connected() also sees the count
        connected_ = true;
        backoff_.reset();
        spdlog::info("mocap: connected to VRPN server {}:{} ({})", params_.server_address, params_.server_port,
                     params_.mode == TransportMode::kUdp ? "UDP" : "TCP");
      } else if (r.status == StreamDecoder::Status::kMessage) {
        if (decoder_.header().type == kUdpDescription && params_.mode == TransportMode::kUdp) {
          note_udp_description(decoder_.header(), decoder_.payload());
        }
        on_message(decoder_.header(), decoder_.payload());
      } else if (r.status == StreamDecoder::Status::kInvalid) {
        drop("bad data from the server: " + r.error.message());
        return;
      } else if (in.empty()) {
        break;
      }
    }
    if (gen == gen_) read_tcp(gen);
  });
}

void MocapClient::read_udp(uint64_t gen) {
  auto from = std::make_shared<udp::endpoint>();
  data_.async_receive_from(asio::buffer(udp_buf_), *from, [this, gen, from](const boost::system::error_code& ec, size_t n) {
    if (gen != gen_) return;
    if (ec) {
      drop("UDP receive failed: " + ec.message());
      return;
    }
    if (!connected_ || !server_datagrams_ || from->address() != *server_datagrams_) {
      ++foreign_datagrams_;
      if (foreign_datagram_log_.allow(now_ns())) {
        spdlog::warn("mocap: ignored a datagram from {}:{}: the server's come from {} ({} more not logged)",
                     from->address().to_string(), from->port(),
                     server_datagrams_ ? server_datagrams_->to_string() : std::string("the address it has not described yet"),
                     foreign_datagram_log_.take_suppressed());
      }
    } else {
      const auto err = for_each_message({udp_buf_.data(), n},
                                        [this](const Header& h, std::span<const uint8_t> p) { on_message(h, p); });
      if (err && rejected_log_.allow(now_ns())) {
        spdlog::warn("mocap: bad datagram from the server ({} bytes): {} ({} more not logged)", n, err.message(),
                     rejected_log_.take_suppressed());
      }
    }
    read_udp(gen);
  });
}

void MocapClient::note_udp_description(const Header& h, std::span<const uint8_t> payload) {
  boost::system::error_code ec;
  const auto text = parse_udp_description(payload);
  auto address = text ? asio::ip::make_address(*text, ec) : asio::ip::address();
  if (!text || ec || h.sender <= 0 || h.sender > 65535) {
    spdlog::warn("mocap: the server's UDP description is malformed: its datagrams will be ignored");
    return;
  }
  // A server bound to every interface may describe itself as such; its datagrams still come
  // from the address we reach it at.
  if (address.is_unspecified()) address = server_.address();
  server_datagrams_ = address;
}

void MocapClient::on_message(const Header& h, std::span<const uint8_t> payload) {
  last_message_ns_ = now_ns();
  std::optional<BodyPose> pose;
  std::error_code ec;
  {
    std::lock_guard lock(mu_);
    pose = session_.on_message(h, payload, last_message_ns_, &ec);
    if (pose) latest_[pose->body] = pose;
  }
  if (ec && rejected_log_.allow(last_message_ns_)) {
    spdlog::warn("mocap: rejected a message (type {}, sender {}): {} ({} more not logged)", h.type, h.sender, ec.message(),
                 rejected_log_.take_suppressed());
  }
  if (pose && on_pose_) on_pose_(*pose);
}

void MocapClient::watch(uint64_t gen) {
  watch_timer_.expires_after(common::from_seconds(std::min(0.05, params_.stale_after_s / 2)));
  watch_timer_.async_wait([this, gen](const boost::system::error_code& ec) {
    if (ec || gen != gen_) return;
    const int64_t now = now_ns();
    const double silent = common::to_seconds(common::Nanos(now - last_message_ns_));
    if (silent > params_.silence_timeout_s) {
      drop("no message from the server for " + std::to_string(silent) + " s");
      return;
    }
    for (size_t i = 0; i < params_.bodies.size(); ++i) {
      const bool s = stale(i, now);
      if (s != was_stale_[i]) {
        if (s) {
          spdlog::warn("mocap: body '{}' is stale (no report for {} s)", to_string(params_.bodies[i]), params_.stale_after_s);
        } else {
          spdlog::info("mocap: body '{}' is reporting", to_string(params_.bodies[i]));
        }
        was_stale_[i] = s;
      }
    }
    watch(gen);
  });
}

void MocapClient::drop(const std::string& reason) {
  if (!reason.empty()) spdlog::warn("mocap: {}; reconnecting", reason);
  ++gen_;
  connected_ = false;
  boost::system::error_code ec;
  tcp_.close(ec);
  acceptor_.close(ec);
  lob_.close(ec);
  data_.close(ec);
  lob_timer_.cancel();
  watch_timer_.cancel();
  schedule_reconnect();
}

void MocapClient::schedule_reconnect() {
  if (!running_) return;
  retry_timer_.expires_after(common::from_seconds(backoff_.next_s()));
  retry_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) connect();
  });
}

std::optional<BodyPose> MocapClient::latest(size_t body) const {
  std::lock_guard lock(mu_);
  return body < latest_.size() ? latest_[body] : std::nullopt;
}

bool MocapClient::stale(size_t body, int64_t now) const {
  const auto p = latest(body);
  return !p || common::to_seconds(common::Nanos(now - p->receive_time_ns)) > params_.stale_after_s;
}

ClientSessionStats MocapClient::stats() const {
  std::lock_guard lock(mu_);
  return session_.stats();
}

}  // namespace alight::protocol::vrpn
