#pragma once

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "../unit/protocol/vrpn/vrpn_vectors.hpp"
#include "protocol/vrpn/wire.hpp"

namespace alight::protocol::vrpn::testing {

// VRPN's UDP mode as a recorded server plays it (its connection-request port, its connect-back,
// its TCP bytes and its datagrams), beside an impostor on 127.0.0.2: for the tests that check
// that a client takes the connect-back and the datagrams from the server only.
class RecordedUdpServer {
 public:
  explicit RecordedUdpServer(const std::string& session)
      : stream_(read_bytes(vector_dir(session) + "/tcp_server_to_client.bin")),
        datagrams_(read_bytes(vector_dir(session) + "/udp_server_to_client_datagrams_concatenated.bin")),
        sizes_(read_datagram_sizes(session)) {}

  // Where the client sends its connection request.
  uint16_t request_port() const { return lob_.local_endpoint().port(); }
  size_t datagram_count() const { return sizes_.size(); }

  // Waits for the client's connection request, which names its listener.
  void take_request() {
    std::vector<uint8_t> req(256);
    boost::asio::ip::udp::endpoint from;
    const size_t n = lob_.receive_from(boost::asio::buffer(req), from);
    const std::string text(reinterpret_cast<const char*>(req.data()), n - 1);
    listener_ = {boost::asio::ip::make_address("127.0.0.1"),
                 static_cast<uint16_t>(std::stoi(text.substr(text.find(' ') + 1)))};
  }

  // The impostor connects to the listener first with the server's bytes; how many bytes the
  // client said to it before the connection ended.
  size_t impostor_connects() {
    boost::asio::ip::tcp::socket impostor(io_);
    impostor.open(boost::asio::ip::tcp::v4());
    impostor.bind({impostor_address_, 0});
    impostor.connect(listener_);
    boost::system::error_code ec;
    boost::asio::write(impostor, boost::asio::buffer(stream_), ec);
    std::vector<uint8_t> buf(4096);
    size_t got = 0;
    while (!ec) got += impostor.read_some(boost::asio::buffer(buf), ec);
    return got;
  }

  // The server connects back, reads the client's cookie and UDP description (which names the
  // port its datagrams go to) and sends its recorded stream.
  void connect_back() {
    server_.connect(listener_);
    std::vector<uint8_t> heard(1024);
    size_t have = 0;
    while (data_to_.port() == 0) {
      have += server_.read_some(boost::asio::buffer(heard.data() + have, heard.size() - have));
      StreamDecoder d;
      std::span<const uint8_t> in(heard.data(), have);
      while (true) {
        const auto r = d.feed(in);
        in = in.subspan(r.consumed);
        if (r.status == StreamDecoder::Status::kMessage && d.header().type == kUdpDescription) {
          data_to_ = {boost::asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(d.header().sender)};
          break;
        }
        ASSERT_NE(r.status, StreamDecoder::Status::kInvalid);
        if (r.status == StreamDecoder::Status::kNeedMore && in.empty()) break;
      }
    }
    boost::asio::write(server_, boost::asio::buffer(stream_));
  }

  // The recorded datagrams, from the impostor's address or from the server's: from the
  // request socket, not the port the server described, as the real server sends them.
  void send_datagrams(bool from_impostor) {
    boost::asio::ip::udp::socket forger(io_, {impostor_address_, 0});
    auto& from = from_impostor ? forger : lob_;
    size_t at = 0;
    for (size_t size : sizes_) {
      from.send_to(boost::asio::buffer(datagrams_.data() + at, size), data_to_);
      at += size;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

 private:
  std::vector<uint8_t> stream_, datagrams_;
  std::vector<size_t> sizes_;
  boost::asio::io_context io_;
  boost::asio::ip::udp::socket lob_{io_, {boost::asio::ip::make_address("127.0.0.1"), 0}};
  boost::asio::ip::address impostor_address_ = boost::asio::ip::make_address("127.0.0.2");
  boost::asio::ip::tcp::endpoint listener_;
  boost::asio::ip::tcp::socket server_{io_};
  boost::asio::ip::udp::endpoint data_to_;
};

}  // namespace alight::protocol::vrpn::testing
