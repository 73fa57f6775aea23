#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include "common/clock.hpp"
#include "drone_app/hal/hal.hpp"
#include "drone_app/platform/ardrone2/gpio.hpp"
#include "drone_app/platform/ardrone2/motor_protocol.hpp"
#include "drone_app/platform/ardrone2/motor_safety.hpp"
#include "drone_app/platform/ardrone2/serial_port.hpp"

namespace alight::drone_app::ardrone2 {

struct MotorBoardParams {
  std::string device = "/dev/ttyO0";
  int baud = 115200;
  // Public sources disagree on which level of a select line (GPIO 171-174) lets its motor hear
  // the init command: FI-Air's inventory calls them "kill" lines (high mutes the motor). Low
  // selects by default; set true if the controllers do not answer.
  bool select_active_high = false;
  int reply_timeout_ms = 200;
  ThrustCurve curve;
  MotorSafetyParams safety;
  double watchdog_rate_hz = 200;
};

// The four motor controllers as the flight application's Motors. A watchdog thread stops them
// when the control loop stops commanding (a missed deadline) or a controller raises its fault
// line; the stop latches until the next init.
class MotorBoard final : public hal::Motors {
 public:
  MotorBoard(MotorBoardParams p, common::Clock& clock, GpioLines& gpio, const hal::Imu& imu);
  ~MotorBoard() override;

  // Opens the port and brings up the controllers one by one. Empty on success, else which
  // motor did not answer and what it sent.
  std::string init();

  bool arm() override;
  void disarm() override;
  void kill() override;
  void command(const std::array<double, 4>& thrust_n) override;
  bool fault() const override;

  std::string fault_reason() const;
  bool armed() const { return armed_; }

 private:
  void select_only(int motor);  // -1: every controller hears the bus
  void watchdog_loop();
  MotorSafetyInputs safety_inputs();

  MotorBoardParams p_;
  common::Clock& clock_;
  GpioLines& gpio_;
  const hal::Imu& imu_;
  MotorSafety safety_;
  SerialPort port_;
  std::mutex write_mu_;  // one speed frame at a time, and armed_'s and killed_'s changes: the loop and a kill
  std::atomic<bool> armed_{false};
  bool killed_ = false;  // under write_mu_
  std::atomic<bool> latched_{false};
  std::atomic<int64_t> last_command_ns_{0};
  mutable std::mutex reason_mu_;
  std::string fault_reason_;
  std::atomic<bool> running_{false};
  std::thread watchdog_;
};

}  // namespace alight::drone_app::ardrone2
