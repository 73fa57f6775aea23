#pragma once

#include <array>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "drone_app/hal/hal.hpp"

// The drone's devices in the simulated world, for FlightRunner in a paced run: the world's
// thread puts each sample as a driver would, and the runner's threads take them through the
// same interfaces as on the drone. Each holds its newest value under its own lock.
namespace alight::drone_app::sim_platform {

class SimImu final : public hal::Imu {
 public:
  void put(const hal::ImuSample& s);
  std::optional<hal::ImuSample> latest() override;  // the newest since the last call
  bool calibrated() const override { return true; }

 private:
  std::mutex mu_;
  std::optional<hal::ImuSample> newest_;
};

// The motors as the AR.Drone 2's board keeps them: a command to disarmed motors is ignored,
// and after a kill nothing arms them again.
class SimMotors final : public hal::Motors {
 public:
  bool arm() override;
  void disarm() override;
  void kill() override;
  void command(const std::array<double, 4>& thrust_n) override;
  bool fault() const override { return false; }
  // For the world: the thrust the motors give now (none while disarmed), and whether they spin.
  std::array<double, 4> thrust() const;
  bool armed() const;

 private:
  mutable std::mutex mu_;
  std::array<double, 4> thrust_n_{};
  bool armed_ = false, killed_ = false;
};

// The camera's driver: the newest image waits for the camera thread (a newer one takes its
// place, as a V4L2 queue of one does), until close().
class SimCamera final : public hal::Camera {
 public:
  void put(hal::CameraImage image);
  std::optional<hal::CameraImage> next_frame() override;
  void close();

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::optional<hal::CameraImage> waiting_;
  bool closed_ = false;
};

// The sonar and the battery: their newest reading, kept.
template <class Device, class Sample>
class SimReading final : public Device {
 public:
  void put(const Sample& s) {
    std::lock_guard l(mu_);
    newest_ = s;
  }
  std::optional<Sample> latest() override {
    std::lock_guard l(mu_);
    return newest_;
  }

 private:
  std::mutex mu_;
  std::optional<Sample> newest_;
};
using SimAltimeter = SimReading<hal::Altimeter, hal::AltitudeSample>;
using SimBattery = SimReading<hal::Battery, hal::BatterySample>;

}  // namespace alight::drone_app::sim_platform
