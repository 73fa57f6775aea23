#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "common/clock.hpp"
#include "drone_app/hal/hal.hpp"
#include "drone_app/platform/ardrone2/gpio.hpp"
#include "drone_app/platform/ardrone2/imu_calibration.hpp"
#include "drone_app/platform/ardrone2/navboard_protocol.hpp"
#include "drone_app/platform/ardrone2/serial_port.hpp"

namespace alight::drone_app::ardrone2 {

struct NavboardParams {
  std::string device = "/dev/ttyO1";
  int baud = 460800;
  ImuScaling scaling;
  CalibrationParams calibration;
  double calibration_timeout_s = 10;
  double max_sonar_m = 6.0;  // longer echoes are the floor missed, not a height
  double imu_stale_s = 0.02; // an older sample is no sample: the board stopped
};

struct NavboardStats {
  NavStreamStats stream;
  uint64_t read_errors = 0;
  uint64_t calibration_attempts = 0;
};

// The navigation board: a reader thread turns the 200 Hz frames into calibrated IMU samples
// and sonar heights, stamped with their arrival on the drone's clock, for the flight
// application's Imu and Altimeter (imu(), altimeter()).
class Navboard {
 public:
  Navboard(NavboardParams p, common::Clock& clock, GpioLines& gpio);
  ~Navboard();
  Navboard(const Navboard&) = delete;
  Navboard& operator=(const Navboard&) = delete;

  // Opens the port, powers the board, restarts its stream and starts the reader. Empty on
  // success, else why not.
  std::string start();
  // Blocks until a still, level calibration succeeds (it retries while the drone is moved) or
  // calibration_timeout_s passes; empty on success, else the last reason.
  std::string calibrate();
  void stop();

  hal::Imu& imu() { return imu_view_; }
  hal::Altimeter& altimeter() { return sonar_view_; }
  NavboardStats stats() const;

 private:
  struct ImuView final : hal::Imu {
    explicit ImuView(Navboard& n) : nav(n) {}
    std::optional<hal::ImuSample> latest() override;
    bool calibrated() const override { return nav.calibrated_; }
    Navboard& nav;
  };
  struct SonarView final : hal::Altimeter {
    explicit SonarView(Navboard& n) : nav(n) {}
    std::optional<hal::AltitudeSample> latest() override;
    Navboard& nav;
  };
  void read_loop();
  void on_frame(const NavFrame& f, int64_t now_ns);

  NavboardParams p_;
  common::Clock& clock_;
  GpioLines& gpio_;
  SerialPort port_;
  ImuView imu_view_{*this};
  SonarView sonar_view_{*this};
  std::thread reader_;
  std::atomic<bool> running_{false};
  std::atomic<bool> calibrated_{false};

  mutable std::mutex mu_;  // guards everything below
  std::condition_variable calibration_cv_;
  ImuCalibrator calibrator_;
  bool calibrating_ = false;
  std::optional<ImuCalibration> calibration_;
  std::string calibration_why_;
  std::optional<hal::ImuSample> imu_;
  std::optional<hal::AltitudeSample> altitude_;
  NavboardStats stats_;
};

}  // namespace alight::drone_app::ardrone2
