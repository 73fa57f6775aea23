#include "protocol/mavlink/timesync.hpp"

#include <algorithm>

namespace alight::protocol::mavlink {

Timesync TimesyncExchange::request(int64_t now_ns, uint8_t target_system,
                                   uint8_t target_component) {
  outstanding_[next_] = now_ns;
  next_ = (next_ + 1) % outstanding_.size();
  return Timesync{0, now_ns, target_system, target_component};
}

std::optional<Timesync> TimesyncExchange::receive(const Timesync& in, uint8_t from_system,
                                                  uint8_t from_component, int64_t now_ns) {
  if (in.tc1 == 0) return Timesync{now_ns, in.ts1, from_system, from_component};
  // Addressed to another system (0: to all, as a sender before the target fields writes).
  if (in.target_system != 0 && in.target_system != system_id_) return std::nullopt;
  if (in.target_component != 0 && in.target_component != component_id_) return std::nullopt;
  const auto mine = std::find(outstanding_.begin(), outstanding_.end(), in.ts1);
  if (in.ts1 == 0 || mine == outstanding_.end()) return std::nullopt;
  *mine = 0;  // one sample a request: a duplicated answer is not a second
  // As a heartbeat from the peer sent at tc1 echoing ours of ts1, held for no time.
  if (sync_.on_heartbeat(protocol::Heartbeat{in.tc1, in.ts1, 0}, now_ns)) ++samples_;
  return std::nullopt;
}

}  // namespace alight::protocol::mavlink
