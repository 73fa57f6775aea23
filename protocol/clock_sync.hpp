#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "protocol/messages.hpp"

namespace alight::protocol {

// Estimates the round-trip time and the offset between our clock and the peer's from
// heartbeat exchanges, as MAVLink's TIMESYNC does: of the last kWindow samples, the one with
// the fastest round trip is trusted most (its one-way delays are the most symmetric).
// Pure: the caller passes the times.
class ClockSync {
 public:
  static constexpr int kWindow = 16;

  // A heartbeat the peer sent, received at local time `now_ns`. Returns true when it carried
  // an echo of ours and so gave a new sample.
  bool on_heartbeat(const Heartbeat& hb, int64_t now_ns);

  // What our next heartbeat should carry, sent at local time `now_ns`.
  Heartbeat make_heartbeat(int64_t now_ns) const;

  bool valid() const { return count_ > 0; }
  // Peer clock minus our clock, ns: peer_time = local_time + offset.
  int64_t offset_ns() const;
  int64_t best_rtt_ns() const;
  int64_t last_rtt_ns() const { return last_rtt_ns_; }
  int64_t to_peer_time(int64_t local_ns) const { return local_ns + offset_ns(); }
  int64_t to_local_time(int64_t peer_ns) const { return peer_ns - offset_ns(); }

 private:
  struct Sample {
    int64_t rtt_ns;
    int64_t offset_ns;
  };
  std::array<Sample, kWindow> samples_{};
  int count_ = 0;
  int next_ = 0;
  int64_t last_rtt_ns_ = 0;
  int64_t peer_send_ns_ = 0;     // the peer's last send time, to echo
  int64_t peer_received_ns_ = 0; // when we got it (local)
  bool have_peer_ = false;
};

}  // namespace alight::protocol
