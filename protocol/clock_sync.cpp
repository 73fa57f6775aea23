#include "protocol/clock_sync.hpp"

#include <algorithm>

namespace alight::protocol {

bool ClockSync::on_heartbeat(const Heartbeat& hb, int64_t now_ns) {
  peer_send_ns_ = hb.send_time_ns;
  peer_received_ns_ = now_ns;
  have_peer_ = true;
  if (hb.echo_time_ns == 0) return false;
  // The peer's stamps are whatever it sends: a difference that would overflow is a bogus
  // sample, not undefined behaviour.
  int64_t rtt = 0, mid = 0, offset = 0;
  if (__builtin_sub_overflow(now_ns, hb.echo_time_ns, &rtt) || __builtin_sub_overflow(rtt, hb.echo_hold_ns, &rtt)) {
    return false;
  }
  if (rtt < 0) return false;  // an echo from before a restart of ours, or a bogus one
  // The peer's send time corresponds to our time now - rtt/2.
  if (__builtin_sub_overflow(now_ns, rtt / 2, &mid) || __builtin_sub_overflow(hb.send_time_ns, mid, &offset)) return false;
  samples_[next_] = {rtt, offset};
  next_ = (next_ + 1) % kWindow;
  if (count_ < kWindow) ++count_;
  last_rtt_ns_ = rtt;
  return true;
}

Heartbeat ClockSync::make_heartbeat(int64_t now_ns) const {
  Heartbeat hb;
  hb.send_time_ns = now_ns;
  if (have_peer_) {
    hb.echo_time_ns = peer_send_ns_;
    hb.echo_hold_ns = now_ns - peer_received_ns_;
  }
  return hb;
}

int64_t ClockSync::offset_ns() const {
  if (count_ == 0) return 0;
  int best = 0;
  for (int i = 1; i < count_; ++i) {
    if (samples_[i].rtt_ns < samples_[best].rtt_ns) best = i;
  }
  return samples_[best].offset_ns;
}

int64_t ClockSync::best_rtt_ns() const {
  if (count_ == 0) return 0;
  int64_t best = samples_[0].rtt_ns;
  for (int i = 1; i < count_; ++i) best = std::min(best, samples_[i].rtt_ns);
  return best;
}

}  // namespace alight::protocol
