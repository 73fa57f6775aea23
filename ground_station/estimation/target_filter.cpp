#include "ground_station/estimation/target_filter.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "common/quaternion.hpp"

namespace alight::ground_station::estimation {

namespace {

using Matrix4d = Eigen::Matrix4d;
using Matrix48 = Eigen::Matrix<double, 4, 8>;

Matrix48 H() {
  Matrix48 h = Matrix48::Zero();
  h.leftCols<4>().setIdentity();
  return h;
}

}  // namespace

Matrix8d TargetFilter::transition(double dt) {
  Matrix8d A = Matrix8d::Identity();
  A.topRightCorner<4, 4>() = dt * Matrix4d::Identity();
  return A;
}

Vector8d TargetFilter::propagate(const Vector8d& s, double dt, Matrix8d* F) const {
  if (p_.model == MotionModel::kCoordinatedTurn) return coordinated_turn(s, dt, F);
  const Matrix8d A = transition(dt);
  if (F) *F = A;
  Vector8d out = A * s;
  out[3] = common::wrap_angle(out[3]);
  return out;
}

TargetFilter::TargetFilter(const FilterParams& p) : p_(p) {
  s_ = p_.x0;
  P_ = p_.P0.asDiagonal();
  initialized_ = p_.init == FilterInit::kPreset;
}

void TargetFilter::reset(const std::optional<Vector4d>& y) {
  ++stats_.resets;
  s_ = p_.x0;
  P_ = p_.P0.asDiagonal();
  last_measurement_.reset();
  initialized_ = p_.init == FilterInit::kPreset;
  if (p_.init == FilterInit::kFirstMeasurement && y) {
    s_.head<4>() = *y;
    initialized_ = true;
  }
}

void TargetFilter::predict(double dt) {
  Matrix8d A;
  s_ = propagate(s_, dt, &A);
  P_ = A * P_ * A.transpose();
  P_.diagonal() += p_.Q;
  P_ = 0.5 * (P_ + P_.transpose());
}

bool TargetFilter::update(const Vector4d& y) {
  const Matrix48 h = H();
  Vector4d nu = y - h * s_;
  nu[3] = common::wrap_angle(nu[3]);  // the short way round +-pi
  const Matrix4d S = h * P_ * h.transpose() + Matrix4d(p_.R.asDiagonal());
  const Eigen::LDLT<Matrix4d> ldlt(S);
  last_nis_ = nu.dot(ldlt.solve(nu));
  if (p_.gating && last_nis_ > p_.gate_nis) return false;
  // K = P H^T S^-1, through the factorisation rather than an explicit inverse.
  const Eigen::Matrix<double, 8, 4> K = ldlt.solve(h * P_).transpose();
  s_ += K * nu;
  s_[3] = common::wrap_angle(s_[3]);
  // Joseph form: stays symmetric and positive semi-definite with the paper's 1e-27 variances.
  const Matrix8d IKH = Matrix8d::Identity() - K * h;
  P_ = IKH * P_ * IKH.transpose() + K * Matrix4d(p_.R.asDiagonal()) * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  return true;
}

StepResult TargetFilter::step(int64_t t_ns, const std::optional<Vector4d>& y) {
  if (have_time_ && t_ns < last_time_ns_) {
    ++stats_.old;
    return StepResult::kRejectedOld;
  }
  if (have_time_ && t_ns == last_time_ns_) {
    ++stats_.duplicate;
    return StepResult::kRejectedDuplicate;
  }
  // A long gap without detections (or the first frame after one): start over.
  if (have_time_ && last_detection_ns_ > 0 && (t_ns - last_detection_ns_) * 1e-9 > p_.reset_after_s) {
    reset(y);
    last_detection_ns_ = 0;
    have_time_ = false;
  }
  if (!initialized_) {
    if (y && p_.init == FilterInit::kFirstMeasurement) {
      s_.head<4>() = *y;
      initialized_ = true;
      last_measurement_ = *y;
      last_detection_ns_ = t_ns;
      last_time_ns_ = t_ns;
      have_time_ = true;
      ++stats_.updates;
      return StepResult::kUpdated;
    }
    return StepResult::kWaiting;
  }
  if (have_time_) predict(std::clamp((t_ns - last_time_ns_) * 1e-9, p_.dt_min_s, p_.dt_max_s));
  last_time_ns_ = t_ns;
  have_time_ = true;
  if (y) {
    if (!update(*y)) {
      ++stats_.gated;
      return StepResult::kGated;
    }
    last_measurement_ = *y;
    last_detection_ns_ = t_ns;
    ++stats_.updates;
    return StepResult::kUpdated;
  }
  if (p_.missed == MissedDetectionPolicy::kHoldLast && last_measurement_) {
    update(*last_measurement_);
    ++stats_.held;
    return StepResult::kHeldLast;
  }
  ++stats_.predicted;
  return StepResult::kPredicted;
}

Vector8d TargetFilter::prediction() const {
  // s_{k+1|k} = A s_{k|k} with the nominal step; then A^(N-1), or the explicit horizon (the
  // models' steps compose, so N-1 of them are one of N-1 times the length).
  const Vector8d s = propagate(s_, p_.nominal_dt_s);
  return propagate(s, p_.horizon_s >= 0 ? p_.horizon_s : p_.nominal_dt_s * std::max(0, p_.N - 1));
}

double TargetFilter::prediction_lead_s() const {
  return p_.nominal_dt_s + (p_.horizon_s >= 0 ? p_.horizon_s : p_.nominal_dt_s * std::max(0, p_.N - 1));
}

const common::ParamTable<FilterParams>& filter_param_table() {
  static const auto table = [] {
    common::ParamTable<FilterParams> t("kf");
    const FilterParams d;
    t.add_choice("model", &FilterParams::model, MotionModel::kConstantVelocity,
                 {{"constant_velocity", MotionModel::kConstantVelocity},
                  {"coordinated_turn", MotionModel::kCoordinatedTurn}},
                 "the target's motion: the paper's constant velocity, or turning at omega (an EKF)")
        .add("x0", &FilterParams::x0, d.x0, "m, rad, m/s, rad/s",
             "initial state [x y z psi vx vy vz omega]")
        .add("P0", &FilterParams::P0, d.P0, "", "initial covariance diagonal, state order",
             {0.0, {}})
        .add("Q", &FilterParams::Q, d.Q, "", "process noise diagonal per step, state order",
             {0.0, {}})
        .add("R", &FilterParams::R, d.R, "", "measurement noise diagonal [Tx Ty Tz psi]",
             {1e-12, {}})
        .add("N", &FilterParams::N, 5, "steps", "prediction steps: s_{k|k+N} = A^(N-1) s_{k+1|k}",
             {1, 600})
        .add("nominal_dt_s", &FilterParams::nominal_dt_s, 1.0 / 60, "s",
             "the prediction's step (camera period)", {1e-4, 1.0})
        .add("horizon_s", &FilterParams::horizon_s, -1.0, "s",
             "if >= 0: predict this far beyond s_{k+1|k} instead of N steps (latency compensation)",
             {-1.0, 5.0})
        .add_choice("missed_detection", &FilterParams::missed, MissedDetectionPolicy::kHoldLast,
                    {{"hold_last", MissedDetectionPolicy::kHoldLast},
                     {"predict_only", MissedDetectionPolicy::kPredictOnly}},
                    "without a detection: reuse the last measurement (the paper) or predict only")
        .add_choice(
            "init", &FilterParams::init, FilterInit::kPreset,
            {{"preset", FilterInit::kPreset}, {"first_measurement", FilterInit::kFirstMeasurement}},
            "start from x0 (the paper), or from the first measurement")
        .add("gating", &FilterParams::gating, false, "",
             "refuse outliers by their normalised innovation squared")
        .add("gate_nis", &FilterParams::gate_nis, 18.47, "",
             "NIS threshold (chi-square, 4 dof; 18.47 is 99.9%)", {1.0, 1e6})
        .add("reset_after_s", &FilterParams::reset_after_s, 3.0, "s",
             "no detection for this long: start over", {0.05, 3600.0})
        .add("dt_min_s", &FilterParams::dt_min_s, 1e-4, "s",
             "frame intervals are clamped to at least this", {1e-6, 1.0})
        .add("dt_max_s", &FilterParams::dt_max_s, 0.5, "s", "and at most this", {1e-3, 10.0});
    t.require("dt_max_s", [](const FilterParams& p) { return p.dt_max_s > p.dt_min_s; }, "dt_max_s > dt_min_s");
    return t;
  }();
  return table;
}

}  // namespace alight::ground_station::estimation
