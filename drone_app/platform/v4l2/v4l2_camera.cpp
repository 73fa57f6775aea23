#include "drone_app/platform/v4l2/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace alight::drone_app::v4l2 {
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
  return (static_cast<int64_t>(rt.tv_sec) - mono.tv_sec) * 1'000'000'000 +
         (rt.tv_nsec - mono.tv_nsec);
}

// The capture formats the driver lists, as their codes' text.
std::string formats_offered(int fd) {
  std::string out;
  v4l2_fmtdesc d{};
  d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (d.index = 0; xioctl(fd, VIDIOC_ENUM_FMT, &d) == 0; ++d.index)
    out += (out.empty() ? "" : ", ") + fourcc_text(d.pixelformat);
  return out.empty() ? "none listed" : out;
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
  const std::string asked = std::to_string(p_.width) + "x" + std::to_string(p_.height) + " " +
                            fourcc_text(fourcc(p_.format));
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<uint32_t>(p_.width);
  fmt.fmt.pix.height = static_cast<uint32_t>(p_.height);
  fmt.fmt.pix.pixelformat = fourcc(p_.format);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) return fail("VIDIOC_S_FMT " + asked);
  // A driver that cannot give what was asked changes the request to what it can.
  if (fmt.fmt.pix.pixelformat != fourcc(p_.format) ||
      static_cast<int>(fmt.fmt.pix.width) != p_.width ||
      static_cast<int>(fmt.fmt.pix.height) != p_.height) {
    errno = EINVAL;
    return fail("asked for " + asked + ", the driver offers " + std::to_string(fmt.fmt.pix.width) +
                "x" + std::to_string(fmt.fmt.pix.height) + " " +
                fourcc_text(fmt.fmt.pix.pixelformat) + " (its formats: " + formats_offered(fd_) +
                ")");
  }
  converter_.emplace(FrameLayout{p_.format, p_.width, p_.height, fmt.fmt.pix.bytesperline});
  if (p_.fps > 0) {
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(p_.fps * 1000 + 0.5);
    if (xioctl(fd_, VIDIOC_S_PARM, &parm) < 0)
      return fail("VIDIOC_S_PARM " + std::to_string(p_.fps) + " fps");
  }
  v4l2_streamparm got{};
  got.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_PARM, &got) == 0 && got.parm.capture.timeperframe.numerator > 0)
    fps_ = static_cast<double>(got.parm.capture.timeperframe.denominator) /
           got.parm.capture.timeperframe.numerator;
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
  watch_.opened(clock_.now().count());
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

std::string V4l2Camera::status() const {
  std::lock_guard lock(status_mu_);
  return lost_.empty()
             ? lost_
             : "camera " + p_.device + " lost (" + lost_ + "): opening it again every second";
}

bool V4l2Camera::reopen(const std::string& why) {
  {
    std::lock_guard lock(status_mu_);
    lost_ = why;
  }
  close();
  while (!stopping_) {
    for (int i = 0; i < 10 && !stopping_; ++i) ::usleep(100'000);
    if (stopping_) break;
    if (open().empty()) {
      std::lock_guard lock(status_mu_);
      lost_.clear();
      ++reopened_;
      return true;
    }
  }
  return false;
}

std::optional<hal::CameraImage> V4l2Camera::next_frame() {
  while (!stopping_ && fd_ >= 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r <= 0 || !(p.revents & POLLIN)) {
      // A timeout or a signal: look at stopping_ again, and whether the camera is still there.
      const auto why = watch_.failed(r > 0 ? p.revents : 0, 0, clock_.now().count());
      if (!why.empty() && !reopen(why)) break;
      continue;
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
      const int err = errno;
      if (err != EAGAIN) ++dropped_;
      const auto why = watch_.failed(0, err == EAGAIN ? 0 : err, clock_.now().count());
      if (!why.empty() && !reopen(why)) break;
      continue;
    }
    watch_.frame(clock_.now().count());
    hal::CameraImage img;
    img.width = p_.width;
    img.height = p_.height;
    img.frame_seq = seq_++;
    const bool monotonic =
        (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    const int64_t t = v4l2_capture_time_ns(b.timestamp.tv_sec, b.timestamp.tv_usec, monotonic,
                                           realtime_minus_monotonic_ns());
    // A driver that stamps nothing gives 0: the dequeue time is the best left.
    img.capture_time_ns =
        (b.timestamp.tv_sec == 0 && b.timestamp.tv_usec == 0) ? clock_.now().count() : t;
    const bool ok =
        b.index < buffers_.size() && b.bytesused <= buffers_[b.index].length &&
        converter_->convert(std::span<const uint8_t>(
                                static_cast<const uint8_t*>(buffers_[b.index].start), b.bytesused),
                            img.gray);
    xioctl(fd_, VIDIOC_QBUF, &b);
    if (!ok) {
      ++dropped_;
      continue;
    }
    return img;
  }
  return std::nullopt;
}

}  // namespace alight::drone_app::v4l2
