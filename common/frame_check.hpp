#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <string>

// Whether two estimates of the drone's pose are in one frame: the mocap's (alight's world) and
// the autopilot's local frame as it is turned back into the world (mavlink.world_yaw_deg). PX4's
// precision landing flies to a LANDING_TARGET's absolute position in its local frame: where that
// frame is not the mocap's (an estimator fed by another origin or axes, a wrong
// world_yaw_deg), it flies to the wrong place without a word. Each autopilot pose is paired with
// the mocap pose nearest its instant; the medians over the last window say how far apart the
// two are. Pure: the caller gives both streams on one clock.
namespace alight::common {

struct FrameCheckConfig {
  double window_s = 2.0;         // the pairs looked at
  size_t min_pairs = 20;         // fewer: nothing is said
  double max_pair_gap_s = 0.05;  // an autopilot pose with no mocap pose this near is not paired
  double max_offset_m = 0.2;     // agree: the median positions this close
  double max_yaw_deg = 10;       // and the median headings this close
};

struct FrameAgreement {
  size_t pairs = 0;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // median of autopilot - mocap, per axis
  double yaw_deg = 0;  // median heading of the autopilot's minus the mocap's
  bool known = false;  // enough pairs to say
  bool agree = false;
  // "0.03 m and 1 deg apart over 57 poses", or why nothing can be said yet.
  std::string text() const;
};

class FrameCheck {
 public:
  explicit FrameCheck(const FrameCheckConfig& config = {}) : config_(config) {}
  void mocap(int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);
  void autopilot(int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);
  FrameAgreement agreement() const;

 private:
  struct Sample {
    int64_t t_ns;
    Eigen::Vector3d p;
    double yaw;
  };
  struct Pair {
    int64_t t_ns;
    Eigen::Vector3d dp;
    double dyaw;
  };
  FrameCheckConfig config_;
  std::deque<Sample> mocap_;  // the last window's, oldest first
  std::deque<Pair> pairs_;
};

}  // namespace alight::common
