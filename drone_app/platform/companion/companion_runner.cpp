#include "drone_app/platform/companion/companion_runner.hpp"

#include <algorithm>

#include "drone_app/image_frame_builder.hpp"

namespace alight::drone_app::companion {

CompanionRunner::CompanionRunner(hal::Camera& camera, protocol::LinkClient& link,
                                 protocol::mavlink::MavlinkPort& autopilot,
                                 const CompanionParams& params)
    : camera_(camera), link_(link), autopilot_(autopilot), p_(params) {}

CompanionRunner::~CompanionRunner() { stop(); }

void CompanionRunner::start() {
  running_ = true;
  camera_thread_ = std::thread([this] { camera_loop(); });
}

void CompanionRunner::stop() {
  if (!running_.exchange(false)) return;
  pose_came_.notify_all();
  if (camera_thread_.joinable()) camera_thread_.join();
}

void CompanionRunner::on_pose(const hal::PoseSample& pose) {
  {
    std::lock_guard lock(mu_);
    poses_.add(pose);
    newest_ = pose;
    last_pose_ns_ = pose.time_ns;
  }
  pose_came_.notify_all();
}

void CompanionRunner::on_target_pose(const hal::PoseSample& pose) {
  std::lock_guard lock(mu_);
  target_poses_.add(pose);
  newest_target_ = pose;
}

void CompanionRunner::on_answer(const protocol::TargetState& answer) {
  std::optional<protocol::mavlink::DronePose> drone;
  {
    std::lock_guard lock(mu_);
    ++stats_.answers;
    const auto it = std::find_if(sent_.begin(), sent_.end(), [&](const Sent& s) {
      return s.capture_time_ns == answer.capture_time_ns && s.capture_time_ns != 0;
    });
    if (it == sent_.end()) {
      // Not an image of ours that is still remembered: without its pose, ArduPilot's vector
      // cannot be made, and a PX4 target this late is worth little.
      ++stats_.answers_unmatched;
      return;
    }
    if (it->pose)
      drone = protocol::mavlink::DronePose{it->pose->p_world_body, it->pose->q_world_body};
  }
  autopilot_.send_answer(answer, drone, p_.t_body_cam, answer.capture_time_ns);
}

void CompanionRunner::on_command(const protocol::Command& command) {
  protocol::CommandAck ack;
  ack.command_id = command.command_id;
  ack.kind = command.kind;
  ack.accepted = false;
  ack.reason =
      "drone_app --platform companion flies nothing: the autopilot lands, and takes its commands "
      "(a kill too) on its own link, from its RC or ground control station";
  link_.send(ack);
}

CompanionStats CompanionRunner::stats() const {
  std::lock_guard lock(mu_);
  return stats_;
}

void CompanionRunner::camera_loop() {
  protocol::JpegEncoder encoder(p_.jpeg_quality);
  while (running_) {
    const auto img = camera_.next_frame();
    if (!img) break;
    int64_t shown_ns = img->capture_time_ns;
    std::optional<hal::PoseSample> pose, target;
    {
      std::unique_lock lock(mu_);
      if (p_.pose_at_stamp) {
        shown_ns -= common::from_seconds(p_.stamp_offset_s).count();
        // Not while the stream is lost: each image would wait the whole while for nothing.
        if (newest_ && newest_->time_ns >= shown_ns - kMaxPoseGapNs) {
          pose_came_.wait_for(lock, common::from_seconds(p_.max_pose_wait_s),
                              [&] { return !running_ || newest_->time_ns >= shown_ns; });
        }
        pose = poses_.at(shown_ns, kMaxPoseGapNs);
        target = target_poses_.at(shown_ns, kMaxPoseGapNs);
      } else {
        pose = newest_;
        target = newest_target_;
      }
    }
    auto frame = make_image_frame(shown_ns, img->frame_seq, img->width, img->height, img->gray,
                                  pose, target, std::nullopt, p_.jpeg ? &encoder : nullptr);
    {
      std::lock_guard lock(mu_);
      ++stats_.frames_sent;
      if (!frame.pose_valid) ++stats_.frames_without_pose;
      sent_[sent_next_] = {shown_ns, frame.pose_valid ? pose : std::nullopt};
      sent_next_ = (sent_next_ + 1) % sent_.size();
    }
    link_.post(std::move(frame));
  }
}

}  // namespace alight::drone_app::companion
