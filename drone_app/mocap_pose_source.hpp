#pragma once

#include "drone_app/hal/hal.hpp"
#include "protocol/vrpn/mocap_client.hpp"

namespace alight::drone_app {

inline hal::PoseSample to_pose_sample(const protocol::vrpn::BodyPose& p) {
  return hal::PoseSample{p.receive_time_ns, p.p_world, p.q_world_body, p.v_world, p.velocity_valid};
}

// The drone's PoseSource on a lab with motion capture: one body of the drone's own VRPN client,
// stamped with its receive time on the drone's clock (what the control loop's freshness check
// needs). Any platform with mocap uses it; the simulator's paced mode does.
class MocapPoseSource final : public hal::PoseSource {
 public:
  MocapPoseSource(const protocol::vrpn::MocapClient& client, size_t body) : client_(client), body_(body) {}

  std::optional<hal::PoseSample> latest() override {
    const auto p = client_.latest(body_);
    if (!p) return std::nullopt;
    return to_pose_sample(*p);
  }

 private:
  const protocol::vrpn::MocapClient& client_;
  size_t body_;
};

}  // namespace alight::drone_app
