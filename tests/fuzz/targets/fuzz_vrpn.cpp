// libFuzzer target: what a VRPN server (or anyone speaking as one) can send a client. The first
// byte picks the path: even, a TCP stream through StreamDecoder; odd, UDP datagrams through the
// datagram walker; both into one ClientSession, descriptions, names and payloads in any order.
// Beyond "no crash, no sanitizer report": every pose it gives is finite and unit, and the
// session's counters account for every message.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

#include "protocol/vrpn/client_session.hpp"
#include "protocol/vrpn/wire.hpp"

namespace {

using namespace alight::protocol::vrpn;

// Aborts, saying which contract broke, so that libFuzzer keeps the input.
#define check(ok) (void)((ok) || (std::fprintf(stderr, "broken: %s (%s:%d)\n", #ok, __FILE__, __LINE__), std::abort(), 0))

void on_message(ClientSession& s, const Header& h, std::span<const uint8_t> payload, int64_t now) {
  const auto pose = s.on_message(h, payload, now);
  if (!pose) return;
  check(pose->p_world.allFinite());
  check(std::abs(pose->q_world_body.norm() - 1.0) < 1e-6);
  check(!pose->velocity_valid || pose->v_world.allFinite());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  static const AxisTransform axes = *axis_preset("z_up", 0.001);
  ClientSession session({{"Tracker0", 0}, {"Tracker0", 1}, {"Rigid Body 1", 0}}, axes);
  const bool udp = data[0] & 1;
  const size_t chunk = data[1] == 0 ? size : data[1];
  std::span<const uint8_t> rest(data + 2, size - 2);
  int64_t now = 0;
  if (udp) {
    // Datagrams of chunk bytes each, as recvfrom would cut them.
    while (!rest.empty()) {
      const auto d = rest.first(std::min(chunk, rest.size()));
      rest = rest.subspan(d.size());
      for_each_message(d, [&](const Header& h, std::span<const uint8_t> p) { on_message(session, h, p, now += 1000); });
    }
  } else {
    StreamDecoder decoder;
    while (!rest.empty()) {
      std::span<const uint8_t> in = rest.first(std::min(chunk, rest.size()));
      rest = rest.subspan(in.size());
      for (int guard = 0;; ++guard) {
        check(guard < 1'000'000);
        const auto r = decoder.feed(in);
        check(r.consumed <= in.size());
        in = in.subspan(r.consumed);
        if (r.status == StreamDecoder::Status::kMessage) on_message(session, decoder.header(), decoder.payload(), now += 1000);
        if (r.status == StreamDecoder::Status::kInvalid) return 0;  // the client drops the connection here
        if (r.status == StreamDecoder::Status::kNeedMore && in.empty()) break;
      }
    }
  }
  const auto& st = session.stats();
  check(st.reports + st.other_devices + st.unknown_sender + st.unknown_type + st.ignored_types + st.malformed +
            st.names_dropped <=
        st.messages);
  return 0;
}
