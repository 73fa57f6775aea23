#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

#include "protocol/messages.hpp"

namespace alight::drone_app {

// Operator commands on their way from the link's thread to the control loop. Start, land and
// abort are latched until the loop takes them; a kill is a flag the loop reads every cycle,
// and the caller stops the motors at once on top of it. Every command is answered. After a
// kill nothing flies again in this run: any other command is refused, saying so.
class CommandLatch {
 public:
  struct Taken {
    bool start = false, land = false, abort = false;
  };

  // From the link's thread: records the command; the acknowledgement to send back. A start
  // is refused, saying why, when start_refused is not empty (the drone cannot arm now): taken
  // and dropped by the mission instead, it would be acknowledged and never flown.
  protocol::CommandAck accept(const protocol::Command& c, std::string_view start_refused = {}) {
    protocol::CommandAck ack;
    ack.command_id = c.command_id;
    ack.kind = c.kind;
    ack.accepted = true;
    if (c.kind == protocol::CommandKind::kKill) {
      kill_ = true;
      ack.reason = "motors stopped";
      return ack;
    }
    if (kill_) {
      ack.accepted = false;
      ack.reason = "the motors were killed: restart drone_app to fly again";
      return ack;
    }
    if (c.kind == protocol::CommandKind::kStartMission && !start_refused.empty()) {
      ack.accepted = false;
      ack.reason = "cannot start: " + std::string(start_refused);
      return ack;
    }
    std::lock_guard lock(mu_);
    taken_.start = taken_.start || c.kind == protocol::CommandKind::kStartMission;
    taken_.land = taken_.land || c.kind == protocol::CommandKind::kLand;
    taken_.abort = taken_.abort || c.kind == protocol::CommandKind::kAbort;
    ack.reason = "queued for the mission";
    return ack;
  }

  // From the loop: the commands since the last call, cleared.
  Taken take() {
    std::lock_guard lock(mu_);
    return std::exchange(taken_, Taken{});
  }
  bool killed() const { return kill_; }

 private:
  std::mutex mu_;
  Taken taken_;
  std::atomic<bool> kill_{false};
};

}  // namespace alight::drone_app
