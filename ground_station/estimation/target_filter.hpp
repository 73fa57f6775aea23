#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "common/coordinated_turn.hpp"
#include "common/params.hpp"

namespace alight::ground_station::estimation {

using Vector4d = Eigen::Matrix<double, 4, 1>;
using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;

enum class MissedDetectionPolicy {
  kHoldLast,     // the paper: the last measurement is used again as the current one
  kPredictOnly,  // no update: the state coasts and the covariance grows
};

enum class MotionModel {
  kConstantVelocity,  // the paper: every rate constant, the velocity's direction too
  kCoordinatedTurn,   // the horizontal velocity turns with the heading, at omega
};

enum class FilterInit {
  kPreset,            // start from the preset's x0 and P0 (the paper)
  kFirstMeasurement,  // position and heading from the first measurement, the rest from x0
};

// The paper's constant-velocity Kalman filter of the target, state
// s = [x y z psi vx vy vz omega] in the world frame (m, rad, m/s, rad/s); or, with the
// coordinated-turn model, an extended Kalman filter of the same state whose horizontal
// velocity turns at omega, as a vehicle's does on a curve.
struct FilterParams {
  MotionModel model = MotionModel::kConstantVelocity;
  Vector8d x0 = Vector8d::Zero();
  Vector8d P0 = Vector8d::Ones();
  Vector8d Q = Vector8d::Constant(1e-14);   // per step, as the paper gives it
  Vector4d R = Vector4d::Constant(0.49);
  int N = 5;                                // s_{k|k+N} = A^(N-1) s_{k+1|k}
  double nominal_dt_s = 1.0 / 60;           // the prediction's step: the camera period
  double horizon_s = -1;                    // >= 0: predict this far ahead of s_{k+1|k} instead
  MissedDetectionPolicy missed = MissedDetectionPolicy::kHoldLast;
  FilterInit init = FilterInit::kPreset;
  bool gating = false;                      // refuse measurements whose NIS exceeds gate_nis
  double gate_nis = 18.47;                  // chi-square, 4 dof, 99.9%
  double reset_after_s = 3.0;               // no detection for this long: start over
  double dt_min_s = 1e-4;                   // frame intervals are clamped to this range
  double dt_max_s = 0.5;
};

using common::coordinated_turn;  // the coordinated-turn model

// The "kf" section, and the paper's presets in config/kf_paper_*.yaml.
const common::ParamTable<FilterParams>& filter_param_table();

enum class StepResult {
  kUpdated,         // a measurement was used
  kHeldLast,        // no detection: the last measurement was used again (kHoldLast)
  kPredicted,       // no detection: predicted only
  kGated,           // a measurement refused by the NIS gate; predicted only
  kRejectedOld,     // capture time before the last one: ignored, state unchanged
  kRejectedDuplicate,  // capture time equal to the last one: ignored, state unchanged
  kWaiting,         // not initialised yet (kFirstMeasurement) and no measurement
};

struct FilterStats {
  uint64_t updates = 0, held = 0, predicted = 0, gated = 0, old = 0, duplicate = 0, resets = 0;
};

// Pure: driven by capture timestamps (the drone's clock), no clock or I/O inside.
class TargetFilter {
 public:
  explicit TargetFilter(const FilterParams& p);

  StepResult step(int64_t capture_time_ns, const std::optional<Vector4d>& measurement);

  bool initialized() const { return initialized_; }
  const Vector8d& state() const { return s_; }        // s_{k|k}
  const Matrix8d& covariance() const { return P_; }   // P_{k|k}
  // The prediction sent to the drone: A^(N-1) s_{k+1|k} with the nominal step, or, with
  // horizon_s >= 0, s_{k+1|k} moved on by horizon_s seconds.
  Vector8d prediction() const;
  // How far ahead of the last capture time prediction() is, s.
  double prediction_lead_s() const;
  double last_nis() const { return last_nis_; }
  const FilterStats& stats() const { return stats_; }
  const FilterParams& params() const { return p_; }

  static Matrix8d transition(double dt);
  // The state dt later under the filter's model, and with F, its Jacobian there.
  Vector8d propagate(const Vector8d& s, double dt, Matrix8d* F = nullptr) const;

 private:
  void reset(const std::optional<Vector4d>& measurement);
  void predict(double dt);
  bool update(const Vector4d& y);

  FilterParams p_;
  bool initialized_ = false;
  bool have_time_ = false;
  int64_t last_time_ns_ = 0;
  int64_t last_detection_ns_ = 0;
  std::optional<Vector4d> last_measurement_;
  Vector8d s_;
  Matrix8d P_;
  double last_nis_ = 0;
  FilterStats stats_;
};

}  // namespace alight::ground_station::estimation
