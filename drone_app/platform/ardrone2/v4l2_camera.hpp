#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "drone_app/hal/hal.hpp"

namespace alight::drone_app::ardrone2 {

struct V4l2CameraParams {
  std::string device = "/dev/video2";
  int width = 320;
  int height = 240;
  int buffers = 4;
};

// The bottom camera through V4L2: UYVY frames by mmap streaming, each converted to GRAY8 and
// stamped on the drone's monotonic clock from its kernel timestamp.
class V4l2Camera final : public hal::Camera {
 public:
  V4l2Camera(V4l2CameraParams p, common::Clock& clock) : p_(std::move(p)), clock_(clock) {}
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Opens the device, sets the format, maps the buffers and starts streaming. Empty on success.
  std::string open();
  // next_frame returns nullopt from here on (the runner's camera thread then ends).
  void stop() { stopping_ = true; }
  std::optional<hal::CameraImage> next_frame() override;
  uint64_t dropped() const { return dropped_; }

 private:
  struct Buffer {
    void* start = nullptr;
    size_t length = 0;
  };
  void close();

  V4l2CameraParams p_;
  common::Clock& clock_;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  std::atomic<bool> stopping_{false};
  uint32_t seq_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace alight::drone_app::ardrone2
