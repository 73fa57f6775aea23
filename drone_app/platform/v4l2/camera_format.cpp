#include "drone_app/platform/v4l2/camera_format.hpp"

#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <cstring>

namespace alight::drone_app::v4l2 {

uint32_t fourcc(PixelFormat f) {
  switch (f) {
    case PixelFormat::kUyvy:
      return V4L2_PIX_FMT_UYVY;
    case PixelFormat::kYuyv:
      return V4L2_PIX_FMT_YUYV;
    case PixelFormat::kYvyu:
      return V4L2_PIX_FMT_YVYU;
    case PixelFormat::kVyuy:
      return V4L2_PIX_FMT_VYUY;
    case PixelFormat::kGrey:
      return V4L2_PIX_FMT_GREY;
    case PixelFormat::kNv12:
      return V4L2_PIX_FMT_NV12;
    case PixelFormat::kNv21:
      return V4L2_PIX_FMT_NV21;
    case PixelFormat::kYu12:
      return V4L2_PIX_FMT_YUV420;
    case PixelFormat::kYv12:
      return V4L2_PIX_FMT_YVU420;
    case PixelFormat::kMjpeg:
      return V4L2_PIX_FMT_MJPEG;
  }
  return 0;
}

std::string fourcc_text(uint32_t code) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xff);
    s += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return s;
}

bool GrayConverter::convert(std::span<const uint8_t> buffer, std::vector<uint8_t>& gray) {
  const auto& l = layout_;
  if (l.width <= 0 || l.height <= 0) return false;
  if (l.format == PixelFormat::kMjpeg) {
    if (!jpeg_) jpeg_.emplace();
    return !jpeg_->jpeg_to_gray(buffer, l.width, l.height, gray);
  }
  // Where the luma bytes lie in a row: every second byte of the packed 4:2:2 formats (from the
  // first where Y leads, the second where a chroma byte does), every byte of a luma plane.
  size_t first = 0, step = 1;
  switch (l.format) {
    case PixelFormat::kYuyv:
    case PixelFormat::kYvyu:
      step = 2;
      break;
    case PixelFormat::kUyvy:
    case PixelFormat::kVyuy:
      first = 1, step = 2;
      break;
    default:
      break;
  }
  if (step == 2 && l.width % 2 != 0) return false;
  const size_t w = static_cast<size_t>(l.width);
  gray.resize(w * static_cast<size_t>(l.height));
  return protocol::luma_to_gray(buffer, l.width, l.height,
                                l.bytes_per_line ? l.bytes_per_line : w * step, first, step, gray);
}

std::string DeviceWatch::failed(short poll_revents, int err, int64_t now_ns) const {
  if (poll_revents & (POLLERR | POLLHUP | POLLNVAL))
    return "the device reports an error or hung up";
  if (err == ENODEV || err == ENXIO || err == EBADF)
    return std::string("VIDIOC_DQBUF: ") + std::strerror(err);
  if (now_ns - last_frame_ns_ > max_silence_ns_) {
    return "no frame for " + std::to_string((now_ns - last_frame_ns_) / 1'000'000) + " ms" +
           (err ? std::string(" (VIDIOC_DQBUF: ") + std::strerror(err) + ")" : std::string());
  }
  return {};
}

int64_t v4l2_capture_time_ns(int64_t tv_sec, int64_t tv_usec, bool monotonic_flag,
                             int64_t realtime_minus_monotonic_ns) {
  const int64_t t = tv_sec * 1'000'000'000 + tv_usec * 1'000;
  return monotonic_flag ? t : t - realtime_minus_monotonic_ns;
}

}  // namespace alight::drone_app::v4l2
