#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/landing_target.hpp"
#include "protocol/mavlink/timesync.hpp"

// The landing-target side of a MAVLink link to an autopilot (the ground station's, or the
// companion computer's on the drone): the bytes of a LANDING_TARGET for each answer, a
// HEARTBEAT as an onboard controller, TIMESYNC requests, and what it makes of the bytes it
// hears back (answers to the autopilot's TIMESYNC requests, samples from the answers to its
// own, the rest of the drone's frames to a listener; everything else counted and ignored). Its
// frames carry the drone's system id, as a companion computer's do. Pure: the caller passes
// the times and moves the bytes.
namespace alight::protocol::mavlink {

struct LinkConfig {
  uint8_t system_id = 1;               // the drone's (its autopilot's) system id
  uint8_t component_id = 191;          // MAV_COMP_ID_ONBOARD_COMPUTER
  uint8_t autopilot_component_id = 1;  // MAV_COMP_ID_AUTOPILOT1: where TIMESYNC requests go
  LandingTargetConfig target;
  std::optional<SigningKey> key;  // signs every frame, accepts only signed ones
};

// Both of the sender's clocks at one instant: the steady one, which every stamp and TIMESYNC
// answer is on, and the system's, from which signing timestamps are made.
struct Instant {
  int64_t steady_ns = 0;
  int64_t unix_ns = 0;
};

struct LinkStats {
  uint64_t landing_targets = 0;         // sent
  uint64_t answers_without_target = 0;  // answers that gave no message (see landing_target)
  uint64_t heartbeats_heard = 0;        // from the drone's system
  uint64_t timesync_answered = 0;       // the autopilot's requests answered
  uint64_t foreign = 0;  // whole frames of other systems, or of messages not used here
};

class LandingTargetLink {
 public:
  explicit LandingTargetLink(LinkConfig config);

  // The frame of the answer's LANDING_TARGET, stamped with the image's capture on the steady
  // clock (never later: PX4 takes a stamp ahead of its clock as a target long lost); empty
  // where the answer gives none.
  std::vector<uint8_t> answer(const protocol::TargetState& answer,
                              const std::optional<DronePose>& drone,
                              const Eigen::Vector3d& t_body_cam, int64_t capture_steady_ns,
                              Instant now);
  std::vector<uint8_t> heartbeat(Instant now);
  // Any other message of ours to the autopilot (a request for its streams), framed as the rest.
  std::vector<uint8_t> message(const Message& m, Instant now);
  std::vector<uint8_t> timesync_request(Instant now);
  // Bytes from the autopilot's side, in pieces of any size: what to send back (answers to
  // TIMESYNC requests), possibly nothing.
  std::vector<uint8_t> receive(std::span<const uint8_t> bytes, Instant now);
  // Each whole frame of the drone's system other than TIMESYNC and HEARTBEAT, with the steady
  // time it came at: true where the listener used it, else it is counted foreign.
  using Listener = std::function<bool(const Frame&, const Message&, int64_t steady_ns)>;
  void listen(Listener listener) { listener_ = std::move(listener); }

  const LinkStats& stats() const { return stats_; }
  const ParserStats& parser_stats() const { return parser_.stats(); }
  // The autopilot's clock from the answers to our requests (valid once one came).
  const protocol::ClockSync& autopilot_clock() const { return timesync_.clock(); }

 private:
  void append(const Message& m, Instant now, std::vector<uint8_t>& out);

  LinkConfig config_;
  Parser parser_;
  TimesyncExchange timesync_;
  uint8_t sequence_ = 0;
  uint64_t last_signing_timestamp_ = 0;
  LinkStats stats_;
  Listener listener_;
};

}  // namespace alight::protocol::mavlink
