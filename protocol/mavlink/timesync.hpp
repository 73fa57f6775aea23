#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "protocol/clock_sync.hpp"
#include "protocol/mavlink/messages.hpp"

// MAVLink's TIMESYNC both ways, for an autopilot's clock: the requests this side sends
// (tc1 0, ts1 its own time), the answers it gives to the autopilot's requests (tc1 its time,
// ts1 the request's), and the answers to its own requests taken as round-trip samples into the
// same ClockSync the link uses (the fastest round trip of the last few trusted most). All times
// in ns, as the message's definition has them. Pure: the caller passes the times.
namespace alight::protocol::mavlink {

class TimesyncExchange {
 public:
  TimesyncExchange(uint8_t system_id, uint8_t component_id)
      : system_id_(system_id), component_id_(component_id) {}

  // The request to send at local time now_ns to (target_system, target_component).
  Timesync request(int64_t now_ns, uint8_t target_system, uint8_t target_component);

  // A TIMESYNC from (from_system, from_component), received at now_ns: the answer to send
  // where it is a request; none where it is an answer, which becomes a sample if it answers a
  // request of ours still outstanding (another component's answers, and stale ones, do not).
  std::optional<Timesync> receive(const Timesync& in, uint8_t from_system, uint8_t from_component,
                                  int64_t now_ns);

  const ClockSync& clock() const { return sync_; }
  uint64_t samples() const { return samples_; }

 private:
  uint8_t system_id_, component_id_;
  std::array<int64_t, 4> outstanding_{};  // the last requests' ts1, 0 where none
  size_t next_ = 0;
  ClockSync sync_;
  uint64_t samples_ = 0;
};

}  // namespace alight::protocol::mavlink
