#include "protocol/vrpn/mocap_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <utility>

namespace alight::protocol::vrpn {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;

namespace {
// Our own ids (each side numbers its senders and types as it likes and describes them).
constexpr int32_t kTypePosQuat = 0;
constexpr int32_t kTypeVelocity = 1;
constexpr int32_t kTypePing = 2;
constexpr int32_t kTypePong = 3;
// Sender 0 is "VRPN Control"; trackers are 1, 2, ... in the order configured.
}  // namespace

struct MocapServer::Peer {
  explicit Peer(tcp::socket s) : socket(std::move(s)) {}
  tcp::socket socket;
  StreamDecoder decoder;
  std::vector<uint8_t> read_buf = std::vector<uint8_t>(8192);
  std::map<int32_t, std::string> senders;  // the client's ids
  std::map<int32_t, std::string> types;
  std::optional<udp::endpoint> udp_to;     // set by the client's UDP description
  bool cookie_ok = false;
  bool open = true;
  uint32_t tcp_seq = 0;
  uint32_t udp_seq = 0;
  std::vector<uint8_t> queued;
  std::vector<uint8_t> in_flight;
  bool writing = false;
  std::string name;
};

MocapServer::MocapServer(asio::io_context& io, MocapServerParams params)
    : io_(io), params_(std::move(params)), acceptor_(io), udp_(io) {}

MocapServer::~MocapServer() = default;

std::error_code MocapServer::start() {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(params_.bind_address, ec);
  if (ec) return ec;
  const tcp::endpoint endpoint(address, params_.port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return ec;
  port_ = acceptor_.local_endpoint().port();
  udp_.open(address.is_v4() ? udp::v4() : udp::v6(), ec);
  if (!ec) udp_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) udp_.bind(udp::endpoint(address, port_), ec);
  if (ec) {
    acceptor_.close();
    return ec;
  }
  running_ = true;
  spdlog::info("mocap server: VRPN on {}:{} (TCP and UDP), {} tracker(s)", params_.bind_address, port_,
               params_.trackers.size());
  accept_next();
  receive_lob();
  return {};
}

void MocapServer::stop() {
  running_ = false;
  boost::system::error_code ec;
  acceptor_.close(ec);
  udp_.close(ec);
  auto peers = peers_;
  for (auto& p : peers) drop_peer(p, "server stopping");
}

void MocapServer::accept_next() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (!running_) return;
    if (!ec) start_peer(std::move(socket));
    accept_next();
  });
}

void MocapServer::receive_lob() {
  udp_.async_receive_from(asio::buffer(lob_buf_), lob_from_, [this](const boost::system::error_code& ec, size_t n) {
    if (!running_) return;
    if (!ec) {
      // "ADDRESS PORT\0": the client listens there for us to connect back.
      const std::string text(reinterpret_cast<const char*>(lob_buf_.data()), n);
      const auto space = text.find(' ');
      boost::system::error_code aec;
      const auto address = asio::ip::make_address(text.substr(0, space), aec);
      int port = 0;
      if (space != std::string::npos) port = std::atoi(text.c_str() + space + 1);
      if (aec || port <= 0 || port > 65535) {
        spdlog::warn("mocap server: ignored a malformed connection request from {}", lob_from_.address().to_string());
      } else {
        const tcp::endpoint back(address, static_cast<uint16_t>(port));
        // A client repeats its request until we connect: ignore repeats for a peer we have.
        bool known = false;
        for (const auto& p : peers_) {
          boost::system::error_code rec;
          known = known || (p->socket.remote_endpoint(rec) == back);
        }
        if (!known) {
          auto socket = std::make_shared<tcp::socket>(io_);
          socket->async_connect(back, [this, socket, back](const boost::system::error_code& cec) {
            if (!running_) return;
            if (cec) {
              spdlog::warn("mocap server: cannot connect back to {}:{}: {}", back.address().to_string(), back.port(),
                           cec.message());
              return;
            }
            start_peer(std::move(*socket));
          });
        }
      }
    }
    receive_lob();
  });
}

void MocapServer::start_peer(tcp::socket socket) {
  auto p = std::make_shared<Peer>(std::move(socket));
  boost::system::error_code ec;
  p->socket.set_option(tcp::no_delay(true), ec);
  const auto remote = p->socket.remote_endpoint(ec);
  p->name = ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
  peers_.push_back(p);
  spdlog::info("mocap server: client {} connected", p->name);

  std::vector<uint8_t> hello;
  const auto cookie = make_cookie();
  hello.assign(cookie.begin(), cookie.end());
  append_message(hello, 0, 0, 0, kSenderDescription, p->tcp_seq++, description_payload(kControlSender));
  for (size_t i = 0; i < params_.trackers.size(); ++i) {
    append_message(hello, 0, 0, static_cast<int32_t>(i + 1), kSenderDescription, p->tcp_seq++,
                   description_payload(params_.trackers[i]));
  }
  const std::pair<int32_t, std::string_view> types[] = {
      {kTypePosQuat, kPosQuatType}, {kTypeVelocity, kVelocityType}, {kTypePing, kPingType}, {kTypePong, kPongType}};
  for (const auto& [id, name] : types) {
    append_message(hello, 0, 0, id, kTypeDescription, p->tcp_seq++, description_payload(name));
  }
  send_tcp(p, std::move(hello));
  read_peer(p);
}

void MocapServer::read_peer(const std::shared_ptr<Peer>& p) {
  p->socket.async_read_some(asio::buffer(p->read_buf), [this, p](const boost::system::error_code& ec, size_t n) {
    if (!p->open) return;
    if (ec) {
      drop_peer(p, ec == asio::error::eof ? "closed the connection" : ec.message());
      return;
    }
    std::span<const uint8_t> in(p->read_buf.data(), n);
    while (p->open) {
      const auto r = p->decoder.feed(in);
      in = in.subspan(r.consumed);
      if (r.status == StreamDecoder::Status::kCookie) {
        if (!std::exchange(p->cookie_ok, true)) ++ready_clients_;
      } else if (r.status == StreamDecoder::Status::kMessage) {
        on_peer_message(p, p->decoder.header(), p->decoder.payload());
      } else if (r.status == StreamDecoder::Status::kInvalid) {
        drop_peer(p, "bad data: " + r.error.message());
        return;
      } else if (in.empty()) {
        break;
      }
    }
    if (p->open) read_peer(p);
  });
}

void MocapServer::on_peer_message(const std::shared_ptr<Peer>& peer, const Header& h,
                                  std::span<const uint8_t> payload) {
  Peer& p = *peer;
  if (h.type == kSenderDescription || h.type == kTypeDescription) {
    if (auto name = parse_description(payload)) {
      (h.type == kSenderDescription ? p.senders : p.types)[h.sender] = std::move(*name);
    } else {
      spdlog::warn("mocap server: client {} sent a malformed description", p.name);
    }
    return;
  }
  if (h.type == kUdpDescription) {
    boost::system::error_code ec;
    const auto address = parse_udp_description(payload);
    const auto ip = address ? asio::ip::make_address(*address, ec) : asio::ip::address();
    if (!address || ec || h.sender <= 0 || h.sender > 65535) {
      spdlog::warn("mocap server: client {} sent a malformed UDP description", p.name);
      return;
    }
    p.udp_to = udp::endpoint(ip, static_cast<uint16_t>(h.sender));
    // Our own UDP description, as the real server sends: where its datagrams come from.
    std::vector<uint8_t> m;
    append_message(m, 0, 0, port_, kUdpDescription, p.tcp_seq++, udp_description_payload(params_.bind_address));
    send_tcp(peer, std::move(m));
    return;
  }
  const auto type = p.types.find(h.type);
  if (type == p.types.end() || type->second != kPingType) return;
  // A ping names one of our trackers through the client's sender id; answer with a pong from
  // our id for the same name.
  const auto sender = p.senders.find(h.sender);
  if (sender == p.senders.end()) return;
  const auto it = std::find(params_.trackers.begin(), params_.trackers.end(), sender->second);
  if (it == params_.trackers.end()) return;
  std::vector<uint8_t> pong;
  append_message(pong, h.sec, h.usec, static_cast<int32_t>(it - params_.trackers.begin() + 1), kTypePong,
                 p.tcp_seq++, {});
  send_tcp(peer, std::move(pong));
}

void MocapServer::send_tcp(const std::shared_ptr<Peer>& p, std::vector<uint8_t> bytes) {
  if (!p->open) return;
  p->queued.insert(p->queued.end(), bytes.begin(), bytes.end());
  if (p->queued.size() > params_.max_queued_bytes) {
    drop_peer(p, "not reading (" + std::to_string(p->queued.size()) + " bytes queued)");
    return;
  }
  write_peer(p);
}

void MocapServer::write_peer(const std::shared_ptr<Peer>& p) {
  if (p->writing || p->queued.empty() || !p->open) return;
  p->in_flight.clear();
  p->in_flight.swap(p->queued);
  p->writing = true;
  asio::async_write(p->socket, asio::buffer(p->in_flight), [this, p](const boost::system::error_code& ec, size_t) {
    p->writing = false;
    if (ec) {
      drop_peer(p, "write failed: " + ec.message());
      return;
    }
    write_peer(p);
  });
}

void MocapServer::drop_peer(const std::shared_ptr<Peer>& p, const std::string& reason) {
  if (!p->open) return;
  p->open = false;
  boost::system::error_code ec;
  p->socket.close(ec);
  peers_.remove(p);
  if (p->cookie_ok) --ready_clients_;
  spdlog::info("mocap server: client {} dropped: {}", p->name, reason);
}

void MocapServer::publish(const std::string& tracker, int32_t sensor, const Eigen::Vector3d& pos,
                          const Eigen::Quaterniond& q, std::optional<Eigen::Vector3d> velocity, double time_s) {
  TrackerPayload t;
  t.sensor = sensor;
  t.vec = pos;
  t.q = q;
  auto pos_payload = pos_quat_payload(t);
  std::optional<std::vector<uint8_t>> vel_payload;
  if (velocity) {
    TrackerPayload v;
    v.sensor = sensor;
    v.vec = *velocity;
    vel_payload = velocity_payload(v);
  }
  const double whole = std::floor(time_s);
  const auto sec = static_cast<uint32_t>(whole);
  const auto usec = static_cast<uint32_t>(std::min(999999.0, std::round((time_s - whole) * 1e6)));
  asio::post(io_, [this, tracker, pos_payload = std::move(pos_payload), vel_payload = std::move(vel_payload), sec, usec] {
    send_reports(tracker, pos_payload, vel_payload ? &*vel_payload : nullptr, sec, usec);
  });
}

void MocapServer::send_reports(const std::string& tracker, const std::vector<uint8_t>& pos,
                               const std::vector<uint8_t>* vel, uint32_t sec, uint32_t usec) {
  const auto it = std::find(params_.trackers.begin(), params_.trackers.end(), tracker);
  if (it == params_.trackers.end() || !running_) return;
  const auto sender = static_cast<int32_t>(it - params_.trackers.begin() + 1);
  auto peers = peers_;
  for (auto& p : peers) {
    if (!p->cookie_ok) continue;
    uint32_t& seq = p->udp_to ? p->udp_seq : p->tcp_seq;
    std::vector<uint8_t> m;
    append_message(m, sec, usec, sender, kTypePosQuat, seq++, pos);
    if (vel) append_message(m, sec, usec, sender, kTypeVelocity, seq++, *vel);
    if (p->udp_to) {
      boost::system::error_code ec;
      udp_.send_to(asio::buffer(m), *p->udp_to, 0, ec);
    } else {
      send_tcp(p, std::move(m));
    }
    ++reports_sent_;
  }
}

}  // namespace alight::protocol::vrpn
