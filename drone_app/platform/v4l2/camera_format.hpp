#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocol/image_codec.hpp"

// A V4L2 camera's frames as the ground station wants them: GRAY8 (its detector works on grey
// levels) on the drone's monotonic clock.
namespace alight::drone_app::v4l2 {

// The pixel formats converted: packed 4:2:2 (UYVY, the AR.Drone 2's bottom camera; YUYV, most
// USB cameras' uncompressed one; YVYU, VYUY), grey, the 4:2:0 ones whose luma plane comes first
// (NV12, NV21, YU12 also called I420, YV12), and Motion-JPEG, which USB cameras give at their
// larger sizes and rates.
enum class PixelFormat { kUyvy, kYuyv, kYvyu, kVyuy, kGrey, kNv12, kNv21, kYu12, kYv12, kMjpeg };

// V4L2's four-character code of a format, and the code as its four characters.
uint32_t fourcc(PixelFormat f);
std::string fourcc_text(uint32_t code);

// One frame's layout as the driver set it.
struct FrameLayout {
  PixelFormat format = PixelFormat::kUyvy;
  int width = 0, height = 0;
  // Of the luma rows, as the driver says; 0 (Motion-JPEG, or a driver that leaves it unset):
  // rows packed.
  size_t bytes_per_line = 0;
};

// Each buffer of a layout to GRAY8, rows packed.
class GrayConverter {
 public:
  explicit GrayConverter(const FrameLayout& layout) : layout_(layout) {}
  // False (gray unchanged in size and meaning nothing) where the buffer does not hold a whole
  // frame of the layout: short, or a JPEG that is damaged or of another size.
  bool convert(std::span<const uint8_t> buffer, std::vector<uint8_t>& gray);

 private:
  FrameLayout layout_;
  std::optional<protocol::ImageDecoder> jpeg_;  // made at the first Motion-JPEG frame
};

// Whether the camera is still there, from its waits and dequeues: gone (the device removed, as
// a USB camera pulled out: ENODEV, or the poll's POLLERR, POLLHUP or POLLNVAL) or silent or
// failing for max_silence_ns since its last frame is lost, and is to be opened again; a frame
// lost now and then is not.
class DeviceWatch {
 public:
  // Three seconds: a USB camera may take one or two to give its first frame.
  explicit DeviceWatch(int64_t max_silence_ns = 3'000'000'000) : max_silence_ns_(max_silence_ns) {}
  void opened(int64_t now_ns) { last_frame_ns_ = now_ns; }
  void frame(int64_t now_ns) { last_frame_ns_ = now_ns; }
  // A wait that gave no frame (poll_revents its result, err 0) or a dequeue that failed (err its
  // errno), at now_ns: why the device is to be taken as lost, or empty.
  std::string failed(short poll_revents, int err, int64_t now_ns) const;

 private:
  int64_t max_silence_ns_;
  int64_t last_frame_ns_ = 0;
};

// A V4L2 buffer's timestamp on CLOCK_MONOTONIC. Kernels before 3.10 (the AR.Drone's 2.6.32)
// stamp buffers with the wall clock and do not set V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC; those
// stamps are moved by realtime_minus_monotonic_ns, measured when the frame is dequeued.
int64_t v4l2_capture_time_ns(int64_t tv_sec, int64_t tv_usec, bool monotonic_flag,
                             int64_t realtime_minus_monotonic_ns);

}  // namespace alight::drone_app::v4l2
