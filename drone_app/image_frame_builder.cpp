#include "drone_app/image_frame_builder.hpp"

namespace alight::drone_app {

protocol::ImageFrame make_image_frame(int64_t capture_time_ns, uint32_t frame_seq, int width,
                                      int height, std::span<const uint8_t> gray,
                                      const std::optional<hal::PoseSample>& pose,
                                      const std::optional<hal::PoseSample>& target,
                                      const std::optional<hal::AltitudeSample>& altitude,
                                      protocol::JpegEncoder* jpeg) {
  protocol::ImageFrame f;
  f.capture_time_ns = capture_time_ns;
  f.frame_seq = frame_seq;
  f.width = static_cast<uint16_t>(width);
  f.height = static_cast<uint16_t>(height);
  if (pose) {
    f.pose_valid = capture_time_ns - pose->time_ns < 100'000'000;
    f.p_world_body = pose->p_world_body;
    f.q_world_body = pose->q_world_body;
    f.v_world_body = pose->v_world_body;
  }
  if (target) {
    f.target_pose_valid = capture_time_ns - target->time_ns < 100'000'000;
    f.p_world_target = target->p_world_body;
    f.q_world_target = target->q_world_body;
  }
  if (altitude) {
    f.altitude_valid = true;
    f.altitude_m = altitude->height_m;
  }
  if (jpeg && !jpeg->encode_gray(gray, width, height, f.pixels)) {
    f.format = protocol::PixelFormat::kJpeg;
  } else {
    f.format = protocol::PixelFormat::kGray8;
    f.pixels.assign(gray.begin(), gray.end());
  }
  return f;
}

}  // namespace alight::drone_app
