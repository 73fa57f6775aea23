#include "drone_app/platform/ardrone2/navboard.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <vector>

namespace alight::drone_app::ardrone2 {

Navboard::Navboard(NavboardParams p, common::Clock& clock, GpioLines& gpio)
    : p_(std::move(p)), clock_(clock), gpio_(gpio), calibrator_(p_.scaling, p_.calibration) {}

Navboard::~Navboard() { stop(); }

std::string Navboard::start() {
  if (const auto why = port_.open(p_.device, p_.baud); !why.empty()) return "navboard: " + why;
  // The board is held in reset until its enable line goes high; then it waits for a command.
  if (!gpio_.set_output(pins::kNavboardEnable, true)) return "navboard: cannot drive its enable line (GPIO 177)";
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::array<uint8_t, 1> stop_cmd{kNavCmdStop}, start_cmd{kNavCmdStart};
  if (!port_.write_all(stop_cmd)) return "navboard: " + p_.device + ": write failed";
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  port_.drain_input();
  if (!port_.write_all(start_cmd)) return "navboard: " + p_.device + ": write failed";
  running_ = true;
  reader_ = std::thread([this] { read_loop(); });
  return {};
}

std::string Navboard::calibrate() {
  std::unique_lock lock(mu_);
  calibrated_ = false;
  calibration_.reset();
  calibration_why_ = "no navdata frames arrived";
  calibrating_ = true;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(p_.calibration_timeout_s);
  calibration_cv_.wait_until(lock, deadline, [&] { return calibration_.has_value() || !running_; });
  calibrating_ = false;
  if (!calibration_) return "IMU calibration failed within " + std::to_string(p_.calibration_timeout_s) + " s: " + calibration_why_;
  calibrated_ = true;
  spdlog::info("navboard: IMU calibrated from {} still samples: gyro bias ({:.1f}, {:.1f}, {:.1f}) LSB, accelerometer "
               "scale {:.4f}",
               calibration_->samples, calibration_->gyro_bias_raw.x(), calibration_->gyro_bias_raw.y(),
               calibration_->gyro_bias_raw.z(), calibration_->accel_scale);
  return {};
}

void Navboard::stop() {
  if (running_.exchange(false)) {
    calibration_cv_.notify_all();
    if (reader_.joinable()) reader_.join();
    const std::array<uint8_t, 1> stop_cmd{kNavCmdStop};
    port_.write_all(stop_cmd);
  }
  port_.close();
}

NavboardStats Navboard::stats() const {
  std::lock_guard lock(mu_);
  return stats_;
}

// The board and the control loop both run at 200 Hz on different clocks, so some cycles fall
// between two frames: those get the previous frame again (a zero-order hold) rather than
// nothing, as long as it is fresh; a board that stopped talking gives nothing at all.
std::optional<hal::ImuSample> Navboard::ImuView::latest() {
  const int64_t now_ns = nav.clock_.now().count();
  std::lock_guard lock(nav.mu_);
  if (!nav.imu_ || (now_ns - nav.imu_->time_ns) * 1e-9 > nav.p_.imu_stale_s) return std::nullopt;
  return nav.imu_;
}

std::optional<hal::AltitudeSample> Navboard::SonarView::latest() {
  std::lock_guard lock(nav.mu_);
  return nav.altitude_;
}

void Navboard::read_loop() {
  NavStream stream;
  std::array<uint8_t, 256> buf{};
  std::vector<NavFrame> frames;
  frames.reserve(16);
  while (running_) {
    const long n = port_.read_some(buf, 50);
    if (n < 0) {
      std::lock_guard lock(mu_);
      ++stats_.read_errors;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a dead port must not spin
      continue;
    }
    if (n == 0) continue;
    const int64_t now_ns = clock_.now().count();
    frames.clear();
    stream.feed(std::span<const uint8_t>(buf.data(), static_cast<size_t>(n)), frames);
    for (const auto& f : frames) on_frame(f, now_ns);
    std::lock_guard lock(mu_);
    stats_.stream = stream.stats();
  }
}

void Navboard::on_frame(const NavFrame& f, int64_t now_ns) {
  std::lock_guard lock(mu_);
  if (calibrating_ && !calibration_) {
    calibrator_.add(f);
    if (calibrator_.full()) {
      ++stats_.calibration_attempts;
      calibration_ = calibrator_.finish(calibration_why_);
      if (calibration_) calibration_cv_.notify_all();
    }
    return;
  }
  if (!calibration_) return;
  imu_ = to_imu_sample(f, p_.scaling, *calibration_, now_ns);
  if (const auto h = sonar_height_m(f.us_echo); h && *h <= p_.max_sonar_m) altitude_ = hal::AltitudeSample{now_ns, *h};
}

}  // namespace alight::drone_app::ardrone2
