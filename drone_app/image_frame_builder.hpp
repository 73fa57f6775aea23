#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "drone_app/hal/hal.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/messages.hpp"

namespace alight::drone_app {

// One camera image as the link carries it: the drone's pose at capture, marked valid when it is
// under 0.1 s old (an older one would place the target wrongly), the platform's pose from the
// same mocap (valid on the same terms), the sonar height, and the
// pixels JPEG-encoded when an encoder is given and succeeds, else raw GRAY8. The flight
// runner's camera thread and the simulator both send what this makes.
protocol::ImageFrame make_image_frame(int64_t capture_time_ns, uint32_t frame_seq, int width,
                                      int height, std::span<const uint8_t> gray,
                                      const std::optional<hal::PoseSample>& pose,
                                      const std::optional<hal::PoseSample>& target,
                                      const std::optional<hal::AltitudeSample>& altitude,
                                      protocol::JpegEncoder* jpeg);

}  // namespace alight::drone_app
