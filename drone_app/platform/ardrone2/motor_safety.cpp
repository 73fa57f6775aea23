#include "drone_app/platform/ardrone2/motor_safety.hpp"

namespace alight::drone_app::ardrone2 {

std::string_view MotorSafety::arm_refusal(const MotorSafetyInputs& in) const {
  if (!in.imu_calibrated) return "the IMU is not calibrated";
  if (in.fault_line) return "a motor controller reports a fault";
  return {};
}

std::string_view MotorSafety::stop_reason(const MotorSafetyInputs& in) const {
  if (in.fault_line) return "a motor controller reports a fault";
  if ((in.now_ns - in.last_command_ns) * 1e-9 > p_.command_timeout_s) return "the control loop missed its deadline";
  return {};
}

}  // namespace alight::drone_app::ardrone2
