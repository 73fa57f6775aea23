#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <thread>

#include "drone_app/hal/hal.hpp"
#include "drone_app/pose_history.hpp"
#include "protocol/link/link_client.hpp"
#include "protocol/mavlink/mavlink_port.hpp"

namespace alight::drone_app::companion {

struct CompanionParams {
  bool jpeg = true;
  int jpeg_quality = 85;
  // Each image with the pose of the instant it shows, stamp_offset_s before its stamp (else
  // with the newest pose), as the flight runner's pose_at_stamp. The pose after that instant is
  // waited for up to max_pose_wait_s, so that the image's pose lies between two poses rather
  // than being the last one before it (a 30 Hz stream's is up to 33 ms old: 3 cm at 1 m/s).
  bool pose_at_stamp = true;
  double stamp_offset_s = 0;
  double max_pose_wait_s = 0.05;
  Eigen::Vector3d t_body_cam = Eigen::Vector3d::Zero();
};

struct CompanionStats {
  uint64_t frames_sent = 0;
  uint64_t frames_without_pose = 0;  // sent with pose_valid false: no pose of their instant
  uint64_t answers = 0;
  uint64_t answers_unmatched = 0;  // for an image no longer remembered (or never sent)
};

// The flight application of a companion computer on a PX4 or ArduPilot vehicle. It flies
// nothing: the autopilot lands. A camera thread streams each image to the ground station with
// the drone's pose of the instant it shows (from the autopilot's estimate or the mocap, as main
// wires it, through on_pose); each answer goes on to the autopilot as a LANDING_TARGET, with
// the pose its image was sent with (ArduPilot's form needs the body's attitude at capture).
// Commands are refused with the reason: the autopilot is commanded on its own link.
class CompanionRunner {
 public:
  CompanionRunner(hal::Camera& camera, protocol::LinkClient& link,
                  protocol::mavlink::MavlinkPort& autopilot, const CompanionParams& params);
  ~CompanionRunner();

  void start();  // the camera thread
  void stop();

  // The drone's and the platform's poses, from the thread that reads them.
  void on_pose(const hal::PoseSample& pose);
  void on_target_pose(const hal::PoseSample& pose);
  // From the link's thread, which is the autopilot port's: both run on one io_context.
  void on_answer(const protocol::TargetState& answer);
  void on_command(const protocol::Command& command);

  CompanionStats stats() const;
  // The newest pose's time on the clock, 0 before the first.
  int64_t last_pose_ns() const { return last_pose_ns_; }

 private:
  void camera_loop();

  hal::Camera& camera_;
  protocol::LinkClient& link_;
  protocol::mavlink::MavlinkPort& autopilot_;
  CompanionParams p_;
  std::atomic<bool> running_{false};
  std::thread camera_thread_;
  std::atomic<int64_t> last_pose_ns_{0};

  mutable std::mutex mu_;  // guards everything below
  std::condition_variable pose_came_;
  PoseHistory poses_, target_poses_;
  std::optional<hal::PoseSample> newest_, newest_target_;
  // The poses the last images were sent with, by their stamp: an answer echoes the stamp.
  struct Sent {
    int64_t capture_time_ns = 0;
    std::optional<hal::PoseSample> pose;
  };
  std::array<Sent, 32> sent_{};
  size_t sent_next_ = 0;
  CompanionStats stats_;
};

}  // namespace alight::drone_app::companion
