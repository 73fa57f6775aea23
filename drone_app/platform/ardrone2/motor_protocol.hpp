#pragma once

#include <array>
#include <cstdint>
#include <optional>

// The AR.Drone 2 motor controllers' serial protocol (/dev/ttyO0, 115200 8N1), and the mapping
// from the mixer's thrusts to their 9-bit PWM. Layout from the public reverse-engineering of
// the board (Perquin; Paparazzi; FI-Air), not from Parrot.
namespace alight::drone_app::ardrone2 {

inline constexpr uint8_t kMotorCmdInit = 0xe0;       // to one selected controller; it answers e0 00
inline constexpr std::array<uint8_t, 2> kMotorInitReply{0xe0, 0x00};
inline constexpr uint8_t kMotorCmdMulticast = 0xa0;  // sent 5 times: all controllers listen to speed frames
inline constexpr int kMotorMulticastRepeats = 5;
inline constexpr uint16_t kMotorPwmMax = 511;        // 9 bits

// Four 9-bit speeds in one 5-byte frame: 001aaaaa aaaabbbb bbbbbccc ccccccdd ddddddd0, motor 1
// first. Values over 511 are clamped.
std::array<uint8_t, 5> encode_speed_frame(const std::array<uint16_t, 4>& pwm);
// The inverse, for tests and for reading a recorded stream; nullopt when the 001 header or the
// trailing zero bit is wrong.
std::optional<std::array<uint16_t, 4>> decode_speed_frame(const std::array<uint8_t, 5>& frame);

// The motor's static thrust is taken as quadratic in PWM, thrust = max_thrust (pwm / 511)^2;
// a first guess until a thrust stand measures the drone's own (docs/lab-guide.md). Below
// min_spin_pwm the motors stall, so a commanded non-zero thrust never goes below it while armed.
struct ThrustCurve {
  double max_thrust_n = 1.75;  // one motor at 511
  uint16_t min_spin_pwm = 20;
};
uint16_t pwm_from_thrust(double thrust_n, const ThrustCurve& c);

}  // namespace alight::drone_app::ardrone2
