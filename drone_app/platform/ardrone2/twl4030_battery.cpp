#include "drone_app/platform/ardrone2/twl4030_battery.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "drone_app/platform/ardrone2/battery_adc.hpp"

namespace alight::drone_app::ardrone2 {

Twl4030Battery::~Twl4030Battery() { stop(); }

bool Twl4030Battery::write_reg(uint8_t slave, uint8_t reg, uint8_t value) {
  const uint8_t tx[2] = {reg, value};
  return ::ioctl(fd_, I2C_SLAVE_FORCE, slave) == 0 && ::write(fd_, tx, 2) == 2;
}

std::optional<uint8_t> Twl4030Battery::read_reg(uint8_t slave, uint8_t reg) {
  uint8_t v = 0;
  if (::ioctl(fd_, I2C_SLAVE_FORCE, slave) != 0 || ::write(fd_, &reg, 1) != 1 || ::read(fd_, &v, 1) != 1) return std::nullopt;
  return v;
}

std::string Twl4030Battery::start() {
  fd_ = ::open(p_.device.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) return "battery: " + p_.device + ": " + std::strerror(errno);
  for (const auto& w : kMadcSetup) {
    if (!write_reg(w.slave, w.reg, w.value)) {
      const std::string why = "battery: " + p_.device + ": TWL4030 set-up write failed: " + std::strerror(errno);
      ::close(fd_);
      fd_ = -1;
      return why;
    }
  }
  running_ = true;
  thread_ = std::thread([this] { loop(); });
  return {};
}

void Twl4030Battery::stop() {
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::optional<hal::BatterySample> Twl4030Battery::latest() {
  std::lock_guard lock(mu_);
  return latest_;
}

void Twl4030Battery::loop() {
  uint64_t failures = 0;
  while (running_) {
    // Start a conversion, give it the period to finish, then read it.
    const bool started = write_reg(kTwlMadcSlave, kMadcCtrlSw1, kMadcStartAll);
    for (double waited = 0; running_ && waited < p_.period_s; waited += 0.05) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const auto ctrl = started ? read_reg(kTwlMadcSlave, kMadcCtrlSw1) : std::nullopt;
    const auto lsb = ctrl && (*ctrl & kMadcEndOfConversion) ? read_reg(kTwlMadcSlave, kMadcGpch0Lsb) : std::nullopt;
    const auto msb = lsb ? read_reg(kTwlMadcSlave, kMadcGpch0Msb) : std::nullopt;
    if (!msb) {
      if (failures++ % 30 == 0) spdlog::warn("battery: no MADC reading from {} ({} failures)", p_.device, failures);
      continue;
    }
    const double v = battery_volts(madc_counts(*lsb, *msb));
    std::lock_guard lock(mu_);
    latest_ = hal::BatterySample{clock_.now().count(), v, battery_fraction(v, p_.empty_v, p_.full_v)};
  }
}

}  // namespace alight::drone_app::ardrone2
