#include "drone_app/platform/ardrone2/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace alight::drone_app::ardrone2 {
namespace {

speed_t speed_of(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return 0;
  }
}

}  // namespace

SerialPort::~SerialPort() { close(); }

std::string SerialPort::open(const std::string& path, int baud) {
  close();
  path_ = path;
  const speed_t speed = speed_of(baud);
  if (speed == 0) return path + ": unsupported baud rate " + std::to_string(baud);
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return path + ": " + std::strerror(errno);
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    const std::string why = path + ": not a serial port (" + std::strerror(errno) + ")";
    ::close(fd);
    return why;
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    const std::string why = path + ": cannot set 8N1 at " + std::to_string(baud) + ": " + std::strerror(errno);
    ::close(fd);
    return why;
  }
  fd_ = fd;
  return {};
}

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  unsent_.clear();
}

long SerialPort::read_some(std::span<uint8_t> buf, int timeout_ms) {
  if (fd_ < 0) return -1;
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0) return errno == EINTR ? 0 : -1;
  if (r == 0) return 0;
  if (p.revents & (POLLERR | POLLNVAL)) return -1;
  const ssize_t n = ::read(fd_, buf.data(), buf.size());
  if (n < 0) return (errno == EAGAIN || errno == EINTR) ? 0 : -1;
  // Readable with nothing to read: the other end hung up (a pty's master closed).
  if (n == 0) return (p.revents & POLLHUP) ? -1 : 0;
  return n;
}

bool SerialPort::read_exact(std::span<uint8_t> buf, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  size_t got = 0;
  while (got < buf.size()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    const long n = read_some(buf.subspan(got), static_cast<int>(left.count()));
    if (n < 0) return false;
    got += static_cast<size_t>(n);
  }
  return true;
}

size_t SerialPort::write_some(std::span<const uint8_t> bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd p{fd_, POLLOUT, 0};
        if (::poll(&p, 1, 20) <= 0) break;
        continue;
      }
      break;
    }
    done += static_cast<size_t>(n);
  }
  return done;
}

bool SerialPort::write_all(std::span<const uint8_t> bytes) {
  if (fd_ < 0) return false;
  if (!unsent_.empty()) {
    const size_t n = write_some(unsent_);
    unsent_.erase(unsent_.begin(), unsent_.begin() + static_cast<std::ptrdiff_t>(n));
    if (!unsent_.empty()) return false;
  }
  const size_t n = write_some(bytes);
  if (n > 0 && n < bytes.size())
    unsent_.assign(bytes.begin() + static_cast<std::ptrdiff_t>(n), bytes.end());
  return n == bytes.size();
}

void SerialPort::drain_input() {
  if (fd_ >= 0) tcflush(fd_, TCIFLUSH);
}

}  // namespace alight::drone_app::ardrone2
