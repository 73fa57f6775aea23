#pragma once

#include <deque>
#include <functional>
#include <optional>

#include "protocol/vrpn/client_session.hpp"
#include "protocol/vrpn/mocap_feed.hpp"
#include "sim/lab_errors.hpp"

namespace alight::drone_app::sim_platform {

// The drone's mocap in lockstep runs: each simulated sample is encoded as the VRPN server
// sends it and decoded by the client's own ClientSession (axes, velocity estimate and all),
// then held back by the configured latency, which may scatter from sample to sample as a
// network's does (never below zero, and never past the next sample: a stream arrives in
// order). No socket, so the run stays deterministic for the seed.
class InProcessMocap {
 public:
  // Poses are stamped at their delivery, on a clock whose time is sim time plus epoch_s.
  InProcessMocap(const std::vector<protocol::vrpn::BodySpec>& bodies,
                 const protocol::vrpn::AxisTransform& axes, double velocity_tau_s, double latency_s,
                 double epoch_s, double latency_jitter_s = 0, uint32_t seed = 1);

  // A sample of body i (in world) taken at t_s; delivered latency_s later (give or take the
  // jitter).
  void push(size_t body, const protocol::vrpn::FeedSample& s);
  // Delivers what is due by now_s; the newest pose of each body so far.
  void deliver(double now_s);
  // Called with each pose as it is delivered.
  void on_pose(std::function<void(const protocol::vrpn::BodyPose&)> handler) {
    on_pose_ = std::move(handler);
  }
  const std::optional<protocol::vrpn::BodyPose>& latest(size_t body) const { return latest_[body]; }

 private:
  struct Pending {
    double due_s;
    std::vector<uint8_t> bytes;  // one VRPN message
  };
  std::vector<protocol::vrpn::BodySpec> bodies_;
  protocol::vrpn::AxisTransform to_mocap_;  // world to the mocap system's axes: the server's side
  protocol::vrpn::ClientSession session_;
  sim::OrderedDelay delay_;
  double epoch_s_;
  uint32_t seq_ = 0;
  std::deque<Pending> pending_;
  std::vector<std::optional<protocol::vrpn::BodyPose>> latest_;
  std::function<void(const protocol::vrpn::BodyPose&)> on_pose_;
};

}  // namespace alight::drone_app::sim_platform
