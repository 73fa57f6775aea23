#include "drone_app/platform/ardrone2/motor_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace alight::drone_app::ardrone2 {

std::array<uint8_t, 5> encode_speed_frame(const std::array<uint16_t, 4>& pwm) {
  // 40 bits: 3 header bits 001, four 9-bit values, one trailing 0 bit.
  uint64_t bits = 0b001;
  for (const uint16_t v : pwm) bits = (bits << 9) | std::min<uint16_t>(v, kMotorPwmMax);
  bits <<= 1;
  std::array<uint8_t, 5> out{};
  for (int i = 0; i < 5; ++i) out[i] = static_cast<uint8_t>(bits >> (8 * (4 - i)));
  return out;
}

std::optional<std::array<uint16_t, 4>> decode_speed_frame(const std::array<uint8_t, 5>& frame) {
  uint64_t bits = 0;
  for (const uint8_t b : frame) bits = (bits << 8) | b;
  if ((bits >> 37) != 0b001 || (bits & 1) != 0) return std::nullopt;
  std::array<uint16_t, 4> pwm{};
  for (int i = 0; i < 4; ++i) pwm[i] = static_cast<uint16_t>((bits >> (1 + 9 * (3 - i))) & 0x1ff);
  return pwm;
}

uint16_t pwm_from_thrust(double thrust_n, const ThrustCurve& c) {
  if (!(thrust_n > 0) || c.max_thrust_n <= 0) return 0;
  const double pwm = kMotorPwmMax * std::sqrt(std::min(thrust_n / c.max_thrust_n, 1.0));
  return static_cast<uint16_t>(std::clamp(std::lround(pwm), static_cast<long>(c.min_spin_pwm), static_cast<long>(kMotorPwmMax)));
}

}  // namespace alight::drone_app::ardrone2
