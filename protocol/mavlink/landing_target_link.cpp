#include "protocol/mavlink/landing_target_link.hpp"

namespace alight::protocol::mavlink {

namespace {

// HEARTBEAT of an onboard computer that flies nothing itself (minimal.xml's values).
constexpr uint8_t kTypeOnboardController = 18;  // MAV_TYPE_ONBOARD_CONTROLLER
constexpr uint8_t kAutopilotInvalid = 8;        // MAV_AUTOPILOT_INVALID
constexpr uint8_t kStateActive = 4;             // MAV_STATE_ACTIVE

}  // namespace

LandingTargetLink::LandingTargetLink(LinkConfig config)
    : config_(std::move(config)),
      parser_(definition, config_.key),
      timesync_(config_.system_id, config_.component_id) {}

void LandingTargetLink::append(const Message& m, Instant now, std::vector<uint8_t>& out) {
  const SigningKey* key = config_.key ? &*config_.key : nullptr;
  uint64_t timestamp = 0;
  if (key) {
    // Strictly increasing on the link, however close together two frames are.
    timestamp = std::max(signing_timestamp(now.unix_ns), last_signing_timestamp_ + 1);
    last_signing_timestamp_ = timestamp;
  }
  append_message(m, sequence_++, config_.system_id, config_.component_id, out, key, timestamp);
}

std::vector<uint8_t> LandingTargetLink::answer(const protocol::TargetState& a,
                                               const std::optional<DronePose>& drone,
                                               const Eigen::Vector3d& t_body_cam,
                                               int64_t capture_steady_ns, Instant now) {
  std::vector<uint8_t> out;
  const int64_t stamp_ns = std::min(capture_steady_ns, now.steady_ns);
  const auto m =
      landing_target(a, drone, t_body_cam,
                     static_cast<uint64_t>(std::max<int64_t>(0, stamp_ns / 1000)), config_.target);
  if (!m) {
    ++stats_.answers_without_target;
    return out;
  }
  append(*m, now, out);
  ++stats_.landing_targets;
  return out;
}

std::vector<uint8_t> LandingTargetLink::heartbeat(Instant now) {
  std::vector<uint8_t> out;
  Heartbeat hb;
  hb.type = kTypeOnboardController;
  hb.autopilot = kAutopilotInvalid;
  hb.system_status = kStateActive;
  append(hb, now, out);
  return out;
}

std::vector<uint8_t> LandingTargetLink::message(const Message& m, Instant now) {
  std::vector<uint8_t> out;
  append(m, now, out);
  return out;
}

std::vector<uint8_t> LandingTargetLink::timesync_request(Instant now) {
  std::vector<uint8_t> out;
  append(timesync_.request(now.steady_ns, config_.system_id, config_.autopilot_component_id), now,
         out);
  return out;
}

std::vector<uint8_t> LandingTargetLink::receive(std::span<const uint8_t> bytes, Instant now) {
  std::vector<uint8_t> out;
  parser_.feed(bytes, [&](const Frame& f) {
    const auto m = message_of(f);
    // Another system's, or our own sent back to us by a router.
    if (!m || f.system_id != config_.system_id || f.component_id == config_.component_id) {
      ++stats_.foreign;
      return;
    }
    if (const auto* ts = std::get_if<Timesync>(&*m)) {
      if (const auto reply = timesync_.receive(*ts, f.system_id, f.component_id, now.steady_ns)) {
        append(*reply, now, out);
        ++stats_.timesync_answered;
      }
    } else if (std::holds_alternative<Heartbeat>(*m)) {
      ++stats_.heartbeats_heard;
    } else if (!listener_ || !listener_(f, *m, now.steady_ns)) {
      ++stats_.foreign;
    }
  });
  return out;
}

}  // namespace alight::protocol::mavlink
