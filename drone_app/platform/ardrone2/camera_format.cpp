#include "drone_app/platform/ardrone2/camera_format.hpp"

namespace alight::drone_app::ardrone2 {

bool uyvy_to_gray(std::span<const uint8_t> uyvy, int width, int height, std::span<uint8_t> gray) {
  if (width <= 0 || height <= 0 || width % 2 != 0) return false;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (uyvy.size() < 2 * n || gray.size() < n) return false;
  for (size_t i = 0; i < n; ++i) gray[i] = uyvy[2 * i + 1];
  return true;
}

int64_t v4l2_capture_time_ns(int64_t tv_sec, int64_t tv_usec, bool monotonic_flag, int64_t realtime_minus_monotonic_ns) {
  const int64_t t = tv_sec * 1'000'000'000 + tv_usec * 1'000;
  return monotonic_flag ? t : t - realtime_minus_monotonic_ns;
}

}  // namespace alight::drone_app::ardrone2
