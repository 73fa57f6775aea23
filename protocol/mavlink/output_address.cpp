#include "protocol/mavlink/output_address.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <charconv>
#include <iterator>
#include <string_view>

namespace alight::protocol::mavlink {

namespace {

// "...:N" split at its last colon, N a whole number within [1, max]; none otherwise.
std::optional<std::pair<std::string, unsigned>> split_number(std::string_view rest, unsigned max) {
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos || colon == 0) return std::nullopt;
  const std::string_view n = rest.substr(colon + 1);
  unsigned value = 0;
  const auto [end, err] = std::from_chars(n.data(), n.data() + n.size(), value);
  if (n.empty() || err != std::errc() || end != n.data() + n.size() || value == 0 || value > max)
    return std::nullopt;
  return std::pair{std::string(rest.substr(0, colon)), value};
}

}  // namespace

std::optional<OutputAddress> parse_output(const std::string& url) {
  constexpr std::string_view kUdp = "udp://", kSerial = "serial://";
  const std::string_view u(url);
  if (u.starts_with(kUdp)) {
    const auto hp = split_number(u.substr(kUdp.size()), 65535);
    if (!hp) return std::nullopt;
    boost::system::error_code ec;
    boost::asio::ip::make_address(hp->first, ec);
    if (ec) return std::nullopt;
    return UdpAddress{hp->first, static_cast<uint16_t>(hp->second)};
  }
  if (u.starts_with(kSerial)) {
    const auto db = split_number(u.substr(kSerial.size()), 4'000'000);
    if (!db || db->first.size() < 2 || db->first.front() != '/') return std::nullopt;
    if (std::find(std::begin(kSerialBauds), std::end(kSerialBauds), db->second) ==
        std::end(kSerialBauds))
      return std::nullopt;
    return SerialAddress{db->first, db->second};
  }
  return std::nullopt;
}

}  // namespace alight::protocol::mavlink
