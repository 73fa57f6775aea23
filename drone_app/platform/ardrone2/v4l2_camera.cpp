#include "drone_app/platform/ardrone2/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "drone_app/platform/ardrone2/camera_format.hpp"

namespace alight::drone_app::ardrone2 {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

int64_t realtime_minus_monotonic_ns() {
  timespec rt{}, mono{};
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (static_cast<int64_t>(rt.tv_sec) - mono.tv_sec) * 1'000'000'000 + (rt.tv_nsec - mono.tv_nsec);
}

}  // namespace

V4l2Camera::~V4l2Camera() { close(); }

std::string V4l2Camera::open() {
  const auto fail = [&](const std::string& what) {
    const std::string why = "camera: " + p_.device + ": " + what + ": " + std::strerror(errno);
    close();
    return why;
  };
  fd_ = ::open(p_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return fail("open");
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<uint32_t>(p_.width);
  fmt.fmt.pix.height = static_cast<uint32_t>(p_.height);
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_UYVY;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) return fail("VIDIOC_S_FMT 320x240 UYVY");
  if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_UYVY || static_cast<int>(fmt.fmt.pix.width) != p_.width ||
      static_cast<int>(fmt.fmt.pix.height) != p_.height) {
    errno = EINVAL;
    return fail("the driver offers " + std::to_string(fmt.fmt.pix.width) + "x" + std::to_string(fmt.fmt.pix.height) +
                " in another format");
  }
  v4l2_requestbuffers req{};
  req.count = static_cast<uint32_t>(p_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count < 2) return fail("VIDIOC_REQBUFS");
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) return fail("VIDIOC_QUERYBUF");
    void* start = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (start == MAP_FAILED) return fail("mmap");
    buffers_.push_back({start, b.length});
    if (xioctl(fd_, VIDIOC_QBUF, &b) < 0) return fail("VIDIOC_QBUF");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0) return fail("VIDIOC_STREAMON");
  return {};
}

void V4l2Camera::close() {
  if (fd_ >= 0) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  for (const auto& b : buffers_) ::munmap(b.start, b.length);
  buffers_.clear();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::optional<hal::CameraImage> V4l2Camera::next_frame() {
  while (!stopping_ && fd_ >= 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r <= 0) continue;  // a timeout or a signal: look at stopping_ again
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN) continue;
      ++dropped_;
      continue;
    }
    hal::CameraImage img;
    img.width = p_.width;
    img.height = p_.height;
    img.frame_seq = seq_++;
    img.gray.resize(static_cast<size_t>(p_.width) * static_cast<size_t>(p_.height));
    const bool monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    const int64_t t = v4l2_capture_time_ns(b.timestamp.tv_sec, b.timestamp.tv_usec, monotonic, realtime_minus_monotonic_ns());
    // A driver that stamps nothing gives 0: the dequeue time is the best left.
    img.capture_time_ns = (b.timestamp.tv_sec == 0 && b.timestamp.tv_usec == 0) ? clock_.now().count() : t;
    const bool ok = b.index < buffers_.size() &&
                    uyvy_to_gray(std::span<const uint8_t>(static_cast<const uint8_t*>(buffers_[b.index].start), b.bytesused),
                                 p_.width, p_.height, img.gray);
    xioctl(fd_, VIDIOC_QBUF, &b);
    if (!ok) {
      ++dropped_;
      continue;
    }
    return img;
  }
  return std::nullopt;
}

}  // namespace alight::drone_app::ardrone2
