#pragma once

#include <cstdint>
#include <span>

// The bottom camera's frames (V4L2, 320x240 UYVY) as the ground station wants them: GRAY8 on
// the drone's monotonic clock.
namespace alight::drone_app::ardrone2 {

// The luma of UYVY (U Y0 V Y1 per pixel pair): every second byte from the second. gray must
// hold width * height bytes; uyvy at least twice that. False (and nothing written) otherwise.
bool uyvy_to_gray(std::span<const uint8_t> uyvy, int width, int height, std::span<uint8_t> gray);

// A V4L2 buffer's timestamp on CLOCK_MONOTONIC. Kernels before 3.10 (the AR.Drone's 2.6.32)
// stamp buffers with the wall clock and do not set V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC; those
// stamps are moved by realtime_minus_monotonic_ns, measured when the frame is dequeued.
int64_t v4l2_capture_time_ns(int64_t tv_sec, int64_t tv_usec, bool monotonic_flag, int64_t realtime_minus_monotonic_ns);

}  // namespace alight::drone_app::ardrone2
