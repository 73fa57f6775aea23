#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <functional>

#include "drone_app/hal/hal.hpp"
#include "protocol/mavlink/autopilot_pose.hpp"
#include "protocol/mavlink/mavlink_port.hpp"

namespace alight::drone_app::companion {

// The drone's pose from its autopilot, on the companion's MAVLink port: the frames the port
// hears go to AutopilotPose and its poses to on_pose, and, where asked, while none comes the
// streams it needs are asked for (AutopilotPose::stream_requests, looked at four times a
// second). On the io_context's thread, the port's; made before the port starts, since it
// listens on it.
class AutopilotPoseInput {
 public:
  using OnPose = std::function<void(const hal::PoseSample&)>;
  AutopilotPoseInput(boost::asio::io_context& io, protocol::mavlink::MavlinkPort& port,
                     const common::Clock& clock,
                     const protocol::mavlink::AutopilotPoseConfig& config, uint8_t system_id,
                     OnPose on_pose, bool ask_for_streams);
  void start();
  void stop();
  const protocol::mavlink::AutopilotPose& pose() const { return pose_; }

 private:
  void tick();

  protocol::mavlink::MavlinkPort& port_;
  OnPose on_pose_;
  bool ask_for_streams_;
  protocol::mavlink::AutopilotPose pose_;
  const common::Clock& clock_;
  uint8_t system_id_;
  boost::asio::steady_timer timer_;
  bool running_ = false;
};

}  // namespace alight::drone_app::companion
