#include "drone_app/platform/ardrone2/imu_calibration.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "common/quaternion.hpp"

namespace alight::drone_app::ardrone2 {
namespace {

Eigen::Vector3d raw_gyro(const NavFrame& f) { return {double(f.gyro[0]), double(f.gyro[1]), double(f.gyro[2])}; }
Eigen::Vector3d raw_acc(const NavFrame& f) { return {double(f.acc[0]), double(f.acc[1]), double(f.acc[2])}; }

}  // namespace

void ImuCalibrator::add(const NavFrame& f) {
  const auto g = raw_gyro(f), a = raw_acc(f);
  gyro_sum_ += g;
  gyro_sq_ += g.cwiseProduct(g);
  acc_sum_ += a;
  acc_sq_ += a.cwiseProduct(a);
  ++n_;
}

std::optional<ImuCalibration> ImuCalibrator::finish(std::string& why) {
  const int n = n_;
  const Eigen::Vector3d gm = gyro_sum_ / std::max(n, 1), am = acc_sum_ / std::max(n, 1);
  const Eigen::Vector3d gv = (gyro_sq_ / std::max(n, 1) - gm.cwiseProduct(gm)).cwiseMax(0.0);
  const Eigen::Vector3d av = (acc_sq_ / std::max(n, 1) - am.cwiseProduct(am)).cwiseMax(0.0);
  *this = ImuCalibrator(s_, p_);
  std::ostringstream os;
  if (n < p_.samples) {
    os << "only " << n << " of " << p_.samples << " samples";
  } else if (const double g_std = gv.cwiseSqrt().maxCoeff() / s_.gyro_lsb_per_dps; g_std > p_.max_gyro_std_dps) {
    os << "the drone moved: gyro std " << g_std << " deg/s > " << p_.max_gyro_std_dps;
  } else if (const double a_std = av.cwiseSqrt().maxCoeff() / s_.accel_lsb_per_g; a_std > p_.max_accel_std_g) {
    os << "the drone moved: accelerometer std " << a_std << " g > " << p_.max_accel_std_g;
  }
  if (!os.str().empty()) {
    why = os.str();
    return std::nullopt;
  }
  // Body-frame specific force at the nominal scale: level and still, it should be (0, 0, -1 g).
  const Eigen::Vector3d f_g = s_.accel_sign.cwiseProduct(am - Eigen::Vector3d::Constant(s_.accel_neutral)) / s_.accel_lsb_per_g;
  const double norm = f_g.norm();
  const double tilt = norm > 0 ? std::acos(std::clamp(-f_g.z() / norm, -1.0, 1.0)) : std::numbers::pi;
  if (std::abs(norm - 1.0) > p_.max_scale_error) {
    os << "gravity reads " << norm << " g: accelerometer scale or wiring wrong";
  } else if (tilt > p_.max_tilt_rad) {
    os << "not level: tilted " << tilt << " rad > " << p_.max_tilt_rad << " (stand the drone on flat ground)";
  }
  if (!os.str().empty()) {
    why = os.str();
    return std::nullopt;
  }
  ImuCalibration c;
  c.samples = n;
  c.gyro_bias_raw = gm;
  c.accel_scale = 1.0 / norm;
  // What remains after the scale is the offset: x and y read 0 and z reads -1 g when level.
  const Eigen::Vector3d expected_raw =
      Eigen::Vector3d::Constant(s_.accel_neutral) +
      s_.accel_sign.cwiseProduct(Eigen::Vector3d(0, 0, -1)) * s_.accel_lsb_per_g / c.accel_scale;
  c.accel_offset_raw = am - expected_raw;
  return c;
}

hal::ImuSample to_imu_sample(const NavFrame& f, const ImuScaling& s, const ImuCalibration& c,
                             int64_t time_ns) {
  hal::ImuSample out;
  out.time_ns = time_ns;
  out.gyro = s.gyro_sign.cwiseProduct(raw_gyro(f) - c.gyro_bias_raw) *
             (common::kRadPerDeg / s.gyro_lsb_per_dps);
  const Eigen::Vector3d centred = raw_acc(f) - Eigen::Vector3d::Constant(s.accel_neutral) - c.accel_offset_raw;
  out.accel = s.accel_sign.cwiseProduct(centred) * (c.accel_scale * s.gravity / s.accel_lsb_per_g);
  return out;
}

}  // namespace alight::drone_app::ardrone2
