#pragma once

#include <cstdint>
#include <optional>

// The drone's vertical speed when mocap no longer gives it: the accelerometer integrated in
// the world frame, pulled towards the rate of the sonar's echoes whenever new ones come. A
// fresh mocap velocity resets it, so the estimate starts right when mocap is lost. World
// frame, z down, m/s.
namespace alight::drone_app::control {

class VerticalSpeedEstimator {
 public:
  struct Params {
    double sonar_gain = 0.2;  // share of the sonar rate's disagreement taken per sonar rate
    // The rate is taken between echoes at least this far apart: over one of a fast sonar's
    // few-millisecond gaps, centimetre noise is metres a second, and the cut below (symmetric
    // about zero, not about the true rate) would then bias the estimate towards zero.
    double min_sonar_baseline_s = 0.04;
    double max_sonar_gap_s = 0.2;  // echoes further apart than this are not differenced
    // A faster rate is the surface below changing (the plate's edge passing under the
    // drone), not the drone moving.
    double max_sonar_rate_mps = 3.0;
  };
  VerticalSpeedEstimator() : VerticalSpeedEstimator(Params{}) {}
  explicit VerticalSpeedEstimator(Params p) : p_(p) {}

  void reset(double vz) {
    vz_ = vz;
    valid_ = true;
  }
  // accel_z: the world-frame vertical acceleration (specific force turned to world, plus g).
  void predict(double accel_z, double dt);
  // A sonar echo: height of the drone over what is below, m, up positive.
  void sonar(int64_t time_ns, double height_m);
  bool valid() const { return valid_; }
  double vz() const { return vz_; }

 private:
  Params p_;
  double vz_ = 0;
  bool valid_ = false;
  std::optional<int64_t> echo_ns_;
  double echo_m_ = 0;
};

}  // namespace alight::drone_app::control
