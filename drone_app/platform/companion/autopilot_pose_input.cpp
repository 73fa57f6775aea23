#include "drone_app/platform/companion/autopilot_pose_input.hpp"

#include <chrono>

namespace alight::drone_app::companion {

namespace mav = protocol::mavlink;

AutopilotPoseInput::AutopilotPoseInput(boost::asio::io_context& io, mav::MavlinkPort& port,
                                       const common::Clock& clock,
                                       const mav::AutopilotPoseConfig& config, uint8_t system_id,
                                       OnPose on_pose, bool ask_for_streams)
    : port_(port),
      on_pose_(std::move(on_pose)),
      ask_for_streams_(ask_for_streams),
      pose_(config),
      clock_(clock),
      system_id_(system_id),
      timer_(io) {
  port_.listen([this](const mav::Frame& f, const mav::Message& m, int64_t now_ns) {
    const bool used = pose_.on_frame(f, m, now_ns, port_.link().autopilot_clock());
    for (const auto& p : pose_.take())
      on_pose_(hal::PoseSample{p.time_ns, p.p_world_body, p.q_world_body, p.v_world_body, true});
    return used;
  });
}

void AutopilotPoseInput::start() {
  running_ = ask_for_streams_;
  tick();
}

void AutopilotPoseInput::stop() {
  running_ = false;
  timer_.cancel();
}

void AutopilotPoseInput::tick() {
  if (!running_) return;
  for (const auto& c : pose_.stream_requests(clock_.now().count(), system_id_))
    port_.send_message(c);
  timer_.expires_after(std::chrono::milliseconds(250));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace alight::drone_app::companion
