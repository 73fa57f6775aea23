#include "drone_app/platform/ardrone2/gpio.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace alight::drone_app::ardrone2 {
namespace {

// Parrot's driver: a pin and a mode (0 input, 1 output low, 2 output high), or a pin and a value.
struct GpioDirection {
  int pin;
  int mode;
};
struct GpioData {
  int pin;
  int value;
};
constexpr unsigned long kGpioDirection = _IOW('p', 0, GpioDirection);
constexpr unsigned long kGpioRead = _IOWR('p', 1, GpioData);

}  // namespace

DevGpio::~DevGpio() {
  if (fd_ >= 0) ::close(fd_);
}

std::string DevGpio::open(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) return path + ": " + std::strerror(errno);
  return {};
}

bool DevGpio::set_output(int pin, bool high) {
  GpioDirection d{pin, high ? 2 : 1};
  return fd_ >= 0 && ::ioctl(fd_, kGpioDirection, &d) == 0;
}

bool DevGpio::set_input(int pin) {
  GpioDirection d{pin, 0};
  return fd_ >= 0 && ::ioctl(fd_, kGpioDirection, &d) == 0;
}

std::optional<bool> DevGpio::read(int pin) {
  GpioData d{pin, 0};
  if (fd_ < 0 || ::ioctl(fd_, kGpioRead, &d) != 0) return std::nullopt;
  return d.value != 0;
}

}  // namespace alight::drone_app::ardrone2
