#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/clock.hpp"

// The drone's hardware, as the flight application sees it: small interfaces of
// pure virtuals only, so a new platform (sim, ardrone2) fails to compile until it provides
// everything. Every sample carries its capture time on the drone's Clock.
namespace alight::drone_app::hal {

struct ImuSample {
  int64_t time_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, body frame
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2, specific force, body frame
};

class Imu {
 public:
  virtual ~Imu() = default;
  // The newest sample since the last call, if any (the loop pulls; no callbacks).
  virtual std::optional<ImuSample> latest() = 0;
  virtual bool calibrated() const = 0;
};

class Motors {
 public:
  virtual ~Motors() = default;
  virtual bool arm() = 0;     // false: refused (fault, not calibrated, killed)
  virtual void disarm() = 0;  // stops the motors at once; safe from any thread
  // The operator's kill: stops the motors at once and refuses every arm() from then on, atomically
  // with a concurrent arm() or command(), so that no interleaving with the loop spins them again.
  // Safe from any thread.
  virtual void kill() = 0;
  // Thrust of each motor (N), in the platform's motor order.
  virtual void command(const std::array<double, 4>& thrust_n) = 0;
  virtual bool fault() const = 0;
};

struct CameraImage {
  int64_t capture_time_ns = 0;  // middle of the exposure
  uint32_t frame_seq = 0;
  int width = 0, height = 0;
  std::vector<uint8_t> gray;  // GRAY8, width * height
};

class Camera {
 public:
  virtual ~Camera() = default;
  // Blocks until the next frame (the camera thread's loop), or nullopt when stopped.
  virtual std::optional<CameraImage> next_frame() = 0;
};

struct PoseSample {
  int64_t time_ns = 0;  // when it arrived, on the drone's clock
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world_body = Eigen::Vector3d::Zero();
  bool velocity_valid = false;
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual std::optional<PoseSample> latest() = 0;  // the newest pose, however old
};

struct AltitudeSample {
  int64_t time_ns = 0;
  double height_m = 0;  // sonar: distance to what is below, m
};

class Altimeter {
 public:
  virtual ~Altimeter() = default;
  virtual std::optional<AltitudeSample> latest() = 0;
};

struct BatterySample {
  int64_t time_ns = 0;
  double volts = 0;
  double fraction = 0;  // 0..1
};

class Battery {
 public:
  virtual ~Battery() = default;
  virtual std::optional<BatterySample> latest() = 0;
};

// What main hands the flight application: one platform's devices and its clock.
struct Platform {
  common::Clock& clock;
  Imu& imu;
  Motors& motors;
  Camera& camera;
  PoseSource& pose;
  Altimeter& altimeter;
  Battery& battery;
  // The landing platform's own pose, where the lab's mocap tracks it: the check that the filter
  // has converged to the truth, and the reference while it converges. Optional.
  PoseSource* target = nullptr;
};

}  // namespace alight::drone_app::hal
