#include "drone_app/platform/sim/sim_devices.hpp"

#include <utility>

namespace alight::drone_app::sim_platform {

void SimImu::put(const hal::ImuSample& s) {
  std::lock_guard l(mu_);
  newest_ = s;
}

std::optional<hal::ImuSample> SimImu::latest() {
  std::lock_guard l(mu_);
  return std::exchange(newest_, std::nullopt);
}

bool SimMotors::arm() {
  std::lock_guard l(mu_);
  if (killed_) return false;
  armed_ = true;
  return true;
}

void SimMotors::disarm() {
  std::lock_guard l(mu_);
  armed_ = false;
  thrust_n_ = {};
}

void SimMotors::kill() {
  std::lock_guard l(mu_);
  killed_ = true;
  armed_ = false;
  thrust_n_ = {};
}

void SimMotors::command(const std::array<double, 4>& thrust_n) {
  std::lock_guard l(mu_);
  if (armed_) thrust_n_ = thrust_n;
}

std::array<double, 4> SimMotors::thrust() const {
  std::lock_guard l(mu_);
  return thrust_n_;
}

bool SimMotors::armed() const {
  std::lock_guard l(mu_);
  return armed_;
}

void SimCamera::put(hal::CameraImage image) {
  {
    std::lock_guard l(mu_);
    waiting_ = std::move(image);
  }
  cv_.notify_one();
}

std::optional<hal::CameraImage> SimCamera::next_frame() {
  std::unique_lock l(mu_);
  cv_.wait(l, [&] { return waiting_ || closed_; });
  if (closed_) return std::nullopt;
  return std::exchange(waiting_, std::nullopt);
}

void SimCamera::close() {
  {
    std::lock_guard l(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

}  // namespace alight::drone_app::sim_platform
