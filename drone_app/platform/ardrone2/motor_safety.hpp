#pragma once

#include <cstdint>
#include <string_view>

// When the AR.Drone 2's motors may spin: the rules, kept apart from the serial port so unit
// tests can walk through them.
namespace alight::drone_app::ardrone2 {

struct MotorSafetyParams {
  double command_timeout_s = 0.05;  // the control loop silent this long while armed: stop
};

struct MotorSafetyInputs {
  int64_t now_ns = 0;
  bool imu_calibrated = false;
  bool fault_line = false;      // the controllers' fault input (GPIO 176)
  int64_t last_command_ns = 0;  // the control loop's last speed command
};

class MotorSafety {
 public:
  explicit MotorSafety(MotorSafetyParams p) : p_(p) {}

  // Empty when arming is allowed, else why not.
  std::string_view arm_refusal(const MotorSafetyInputs& in) const;
  // Called by the watchdog while armed: empty to keep running, else why the motors stop now.
  std::string_view stop_reason(const MotorSafetyInputs& in) const;

 private:
  MotorSafetyParams p_;
};

}  // namespace alight::drone_app::ardrone2
