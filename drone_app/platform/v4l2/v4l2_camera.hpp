#pragma once

#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "drone_app/hal/hal.hpp"
#include "drone_app/platform/v4l2/camera_format.hpp"

namespace alight::drone_app::v4l2 {

struct V4l2CameraParams {
  std::string device = "/dev/video2";
  int width = 320;
  int height = 240;
  PixelFormat format = PixelFormat::kUyvy;
  double fps = 0;  // frames a second asked of the driver; 0: its own rate
  int buffers = 4;
};

// A camera through V4L2 (the AR.Drone 2's bottom camera, a companion computer's USB or CSI
// camera): frames by mmap streaming in the format asked for, each converted to GRAY8 and
// stamped on the drone's monotonic clock from its kernel timestamp. A camera lost while it
// streams (a USB camera pulled out, a driver that stops: DeviceWatch) is closed and opened
// again every second until it is back; status() says so meanwhile.
class V4l2Camera final : public hal::Camera {
 public:
  V4l2Camera(V4l2CameraParams p, common::Clock& clock) : p_(std::move(p)), clock_(clock) {}
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Opens the device, sets the format (and the rate, where asked), maps the buffers and starts
  // streaming. Empty on success; else what failed, with what the driver offers instead where
  // it would not take the format.
  std::string open();
  // next_frame returns nullopt from here on (the runner's camera thread then ends).
  void stop() { stopping_ = true; }
  std::optional<hal::CameraImage> next_frame() override;
  // Frames that could not be dequeued or converted.
  uint64_t dropped() const { return dropped_; }
  // The rate the driver set (0 where it says none).
  double fps() const { return fps_; }
  // Empty while it streams; else why it was lost, while it is being opened again (any thread).
  std::string status() const;
  uint64_t reopened() const { return reopened_; }

 private:
  struct Buffer {
    void* start = nullptr;
    size_t length = 0;
  };
  void close();
  // Closes the lost device and opens it again every second until it is back (true) or the
  // camera is stopped (false).
  bool reopen(const std::string& why);

  V4l2CameraParams p_;
  common::Clock& clock_;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  std::optional<GrayConverter> converter_;
  DeviceWatch watch_;
  mutable std::mutex status_mu_;
  std::string lost_;  // guarded by status_mu_
  std::atomic<uint64_t> reopened_{0};
  std::atomic<bool> stopping_{false};
  uint32_t seq_ = 0;
  std::atomic<uint64_t> dropped_{0};
  double fps_ = 0;
};

}  // namespace alight::drone_app::v4l2
