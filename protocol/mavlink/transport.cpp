#include "protocol/mavlink/transport.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <deque>
#include <optional>
#include <utility>

namespace alight::protocol::mavlink {

namespace asio = boost::asio;

namespace {

class UdpTransport final : public MavlinkTransport {
 public:
  UdpTransport(asio::io_context& io, UdpAddress to) : socket_(io), address_(std::move(to)) {}

  std::error_code open(OnBytes on_bytes) override {
    boost::system::error_code ec;
    const asio::ip::udp::endpoint at(asio::ip::make_address(address_.host, ec), address_.port);
    if (!ec) socket_.open(at.protocol(), ec);
    if (!ec) socket_.bind(address_.listen ? at : asio::ip::udp::endpoint(at.protocol(), 0), ec);
    if (ec) return ec;
    if (!address_.listen) to_ = at;
    on_bytes_ = std::move(on_bytes);
    running_ = true;
    receive_more();
    return {};
  }
  void close() override {
    running_ = false;
    boost::system::error_code ec;
    socket_.close(ec);
  }
  void send(std::vector<uint8_t> bytes) override {
    if (bytes.empty() || !running_) return;
    if (!to_) {  // listening, and nobody has sent yet
      ++failures_;
      return;
    }
    boost::system::error_code ec;
    socket_.send_to(asio::buffer(bytes), *to_, 0, ec);
    if (ec) ++failures_;
  }
  uint64_t failures() const override { return failures_; }

 private:
  void receive_more() {
    socket_.async_receive_from(asio::buffer(buf_), from_,
                               [this](const boost::system::error_code& ec, size_t n) {
                                 if (!running_ || ec == asio::error::operation_aborted) return;
                                 // An ICMP "port unreachable" of an earlier send reads as an error
                                 // here: the next read goes on.
                                 if (!ec) {
                                   if (address_.listen) to_ = from_;
                                   on_bytes_(std::span<const uint8_t>(buf_.data(), n));
                                 }
                                 receive_more();
                               });
  }

  asio::ip::udp::socket socket_;
  UdpAddress address_;
  std::optional<asio::ip::udp::endpoint> to_;
  asio::ip::udp::endpoint from_;
  OnBytes on_bytes_;
  std::array<uint8_t, 2048> buf_{};
  uint64_t failures_ = 0;
  bool running_ = false;
};

class SerialTransport final : public MavlinkTransport {
 public:
  SerialTransport(asio::io_context& io, SerialAddress at)
      : port_(io),
        reopen_(io),
        at_(std::move(at)),
        // A tenth of a second of the line (ten bits a byte), and never less than one frame.
        queue_limit_(std::max<size_t>(280, at_.baud / 100)) {}

  std::error_code open(OnBytes on_bytes) override {
    on_bytes_ = std::move(on_bytes);
    if (const auto ec = open_port()) return ec;
    running_ = true;
    read_more();
    return {};
  }
  void close() override {
    running_ = false;
    reopen_.cancel();
    boost::system::error_code ec;
    port_.close(ec);
  }
  void send(std::vector<uint8_t> bytes) override {
    if (bytes.empty() || !running_) return;
    if (!port_.is_open()) {
      ++failures_;
      return;
    }
    queued_ += bytes.size();
    queue_.push_back(std::move(bytes));
    // The one on the line (the front, while writing) goes on; the oldest after it make room.
    const size_t keep = writing_ ? 1 : 0;
    while (queued_ > queue_limit_ && queue_.size() > keep + 1) {
      queued_ -= queue_[keep].size();
      queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(keep));
      ++failures_;
    }
    if (!writing_) write_next();
  }
  uint64_t failures() const override { return failures_; }

 private:
  std::error_code open_port() {
    boost::system::error_code ec;
    port_.open(at_.device, ec);
    if (ec) return ec;
    using base = asio::serial_port_base;
    port_.set_option(base::baud_rate(at_.baud), ec);
    if (!ec) port_.set_option(base::character_size(8), ec);
    if (!ec) port_.set_option(base::parity(base::parity::none), ec);
    if (!ec) port_.set_option(base::stop_bits(base::stop_bits::one), ec);
    if (!ec) port_.set_option(base::flow_control(base::flow_control::none), ec);
    if (ec) {
      boost::system::error_code ignored;
      port_.close(ignored);
    }
    return ec;
  }

  void read_more() {
    port_.async_read_some(asio::buffer(buf_),
                          [this](const boost::system::error_code& ec, size_t n) {
                            if (!running_ || ec == asio::error::operation_aborted) return;
                            if (ec) return lost(ec);
                            on_bytes_(std::span<const uint8_t>(buf_.data(), n));
                            read_more();
                          });
  }

  void write_next() {
    writing_ = true;
    asio::async_write(port_, asio::buffer(queue_.front()),
                      [this, opened = opened_](const boost::system::error_code& ec, size_t) {
                        // A write that ended after its device was lost (its queue gone with it) is
                        // over.
                        if (!running_ || opened != opened_) return;
                        writing_ = false;
                        queued_ -= queue_.front().size();
                        queue_.pop_front();
                        if (ec) return lost(ec);
                        if (!queue_.empty()) write_next();
                      });
  }

  void lost(const boost::system::error_code& ec) {
    if (!port_.is_open()) return;  // the read and the write can both fail on one loss
    spdlog::warn("mavlink: {} failed: {}; opening it again every second", at_.device, ec.message());
    boost::system::error_code ignored;
    port_.close(ignored);
    ++opened_;
    failures_ += queue_.size();
    queue_.clear();
    queued_ = 0;
    writing_ = false;
    try_reopen();
  }

  void try_reopen() {
    reopen_.expires_after(std::chrono::seconds(1));
    reopen_.async_wait([this](const boost::system::error_code& ec) {
      if (ec || !running_) return;
      if (open_port()) return try_reopen();
      spdlog::info("mavlink: {} open again", at_.device);
      read_more();
    });
  }

  asio::serial_port port_;
  asio::steady_timer reopen_;
  SerialAddress at_;
  size_t queue_limit_;
  OnBytes on_bytes_;
  std::deque<std::vector<uint8_t>> queue_;
  size_t queued_ = 0;
  bool writing_ = false, running_ = false;
  uint64_t opened_ = 0;  // how many times the device was lost: a write's handler knows its own
  std::array<uint8_t, 1024> buf_{};
  uint64_t failures_ = 0;
};

}  // namespace

std::unique_ptr<MavlinkTransport> make_transport(asio::io_context& io, const OutputAddress& to) {
  if (const auto* u = std::get_if<UdpAddress>(&to)) return std::make_unique<UdpTransport>(io, *u);
  return std::make_unique<SerialTransport>(io, std::get<SerialAddress>(to));
}

}  // namespace alight::protocol::mavlink
