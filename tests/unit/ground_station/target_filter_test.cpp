#include "ground_station/estimation/target_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <random>

#include "common/config.hpp"
#include "common/quaternion.hpp"

namespace alight::ground_station::estimation {
namespace {

FilterParams preset(const std::string& name) {
  auto cfg = common::Config::from_file(std::string(ALIGHT_CONFIG_DIR) + "/" + name);
  return cfg.get(filter_param_table());
}

constexpr int64_t kFrameNs = 16'666'667;  // 60 Hz

// A target moving at constant velocity, measured at 60 Hz with vision-like noise.
struct Truth {
  Eigen::Vector3d p0{0.0, 0.0, -0.2}, v{0.2, 0.05, 0.0};
  double psi0 = 0.3, omega = 0.0;
  Vector4d at(double t) const {
    Vector4d y;
    y << p0 + v * t, common::wrap_angle(psi0 + omega * t);
    return y;
  }
};

Vector4d noisy(const Vector4d& y, std::mt19937& rng, double sp = 0.02, double sa = 0.01) {
  std::normal_distribution<double> n(0, 1);
  Vector4d out = y;
  for (int i = 0; i < 3; ++i) out[i] += sp * n(rng);
  out[3] = common::wrap_angle(out[3] + sa * n(rng));
  return out;
}

TEST(FilterPresets, AreThePapersValues) {
  const auto s = preset("kf_paper_static.yaml");
  EXPECT_EQ(s.x0, (Vector8d() << 0.5, -0.5, -0.2, 0, 0, 0, 0, 0).finished());
  EXPECT_EQ(s.P0, (Vector8d() << 2.25, 2.25, 1e-27, 2.25, 1e-27, 1e-27, 1e-27, 1e-27).finished());
  EXPECT_EQ(s.Q, Vector8d::Constant(1e-14));
  EXPECT_EQ(s.R.head<3>(), Eigen::Vector3d::Constant(0.49));
  EXPECT_DOUBLE_EQ(s.R[3], 0.01449 * 0.01449);  // written as a decimal, equal to the last bit or so
  EXPECT_EQ(s.N, 5);
  const auto m = preset("kf_paper_moving.yaml");
  EXPECT_EQ(m.x0, (Vector8d() << -0.5, -0.5, -0.2, 0.15, 0, 0, 0, 0).finished());
  EXPECT_EQ(m.P0, (Vector8d() << 4, 4, 1e-27, 2.25, 0.01, 0.01, 1e-27, 1e-27).finished());
  EXPECT_EQ(m.Q, (Vector8d() << 1e-14, 1e-14, 1e-14, 1e-14, 1e-7, 1e-7, 1e-27, 1e-7).finished());
  EXPECT_NEAR(m.R[3], 0.01449 * 0.01449, 1e-18);
  EXPECT_EQ(m.missed, MissedDetectionPolicy::kHoldLast);
}

TEST(Filter, MovingTargetConvergesWithTheMovingPreset) {
  auto p = preset("kf_paper_moving.yaml");
  TargetFilter f(p);
  Truth truth;
  std::mt19937 rng(1);
  for (int k = 0; k <= 60 * 20; ++k) {
    const double t = k / 60.0;
    ASSERT_EQ(f.step(k * kFrameNs, noisy(truth.at(t), rng)), StepResult::kUpdated);
    if (k == 60 * 20) {
      // The paper's tuning (R = 0.49 m^2 against Q = 1e-7 on velocity) trusts the model and
      // converges in seconds, not frames. After 20 s:
      EXPECT_LT((f.state().head<3>() - truth.at(t).head<3>()).norm(), 0.03);
      EXPECT_LT((f.state().segment<2>(4) - truth.v.head<2>()).norm(), 0.02);
      EXPECT_NEAR(common::wrap_angle(f.state()[3] - truth.psi0), 0, 0.01);
    }
  }
}

TEST(Filter, StaticTargetWithTheStaticPreset) {
  TargetFilter f(preset("kf_paper_static.yaml"));
  Truth truth;
  truth.v.setZero();
  truth.p0 = {1.0, 0.4, -0.2};
  std::mt19937 rng(2);
  for (int k = 0; k <= 600; ++k) f.step(k * kFrameNs, noisy(truth.at(0), rng));
  EXPECT_LT((f.state().head<3>() - truth.p0).norm(), 0.01);
  EXPECT_LT(f.state().segment<3>(4).norm(), 1e-6);  // velocities held at zero by P0 and Q
}

TEST(Filter, MissedDetectionsHoldLastOrPredictOnly) {
  for (const auto policy : {MissedDetectionPolicy::kHoldLast, MissedDetectionPolicy::kPredictOnly}) {
    auto p = preset("kf_paper_moving.yaml");
    p.missed = policy;
    TargetFilter f(p);
    Truth truth;
    std::mt19937 rng(3);
    int k = 0;
    for (; k < 60 * 15; ++k) f.step(k * kFrameNs, noisy(truth.at(k / 60.0), rng));
    const Vector8d before = f.state();
    const double var_before = f.covariance()(0, 0);
    double prev_var = var_before;
    for (int j = 0; j < 60; ++j, ++k) {  // one second without detections
      const auto r = f.step(k * kFrameNs, std::nullopt);
      EXPECT_EQ(r, policy == MissedDetectionPolicy::kHoldLast ? StepResult::kHeldLast : StepResult::kPredicted);
      if (policy == MissedDetectionPolicy::kPredictOnly) {
        EXPECT_GE(f.covariance()(0, 0), prev_var);  // grows without updates
        prev_var = f.covariance()(0, 0);
      }
    }
    const Eigen::Vector3d moved = f.state().head<3>() - before.head<3>();
    if (policy == MissedDetectionPolicy::kPredictOnly) {
      // It coasts on its velocity: about 0.2 m in x over the second.
      EXPECT_NEAR(moved.x(), truth.v.x(), 0.03);
      EXPECT_GT(f.covariance()(0, 0), var_before);
    } else {
      // Pulled back towards the last measurement: it moves less than the target did.
      EXPECT_LT(moved.x(), truth.v.x());
    }
  }
}

TEST(Filter, HeadingThroughPlusMinusPi) {
  // The paper's moving preset pins the turn rate (P0 1e-27, Q 1e-7); here it is free to be
  // learnt, since what is tested is the wrapping of the heading through +-pi.
  auto p = preset("kf_paper_moving.yaml");
  p.x0[3] = 2.8;
  p.P0[7] = 1.0;
  p.Q[7] = 1e-6;
  TargetFilter f(p);
  Truth truth;
  truth.psi0 = 2.8;
  truth.omega = 0.5;  // crosses pi after 0.68 s
  std::mt19937 rng(4);
  double worst = 0, prev = p.x0[3];
  for (int k = 0; k < 60 * 6; ++k) {
    const double t = k / 60.0;
    f.step(k * kFrameNs, noisy(truth.at(t), rng, 0.02, 0.005));
    EXPECT_GT(f.state()[3], -M_PI);
    EXPECT_LE(f.state()[3], M_PI);
    EXPECT_LT(std::abs(common::wrap_angle(f.state()[3] - prev)), 0.1) << "a jump at " << t << " s";
    prev = f.state()[3];
    if (t > 3) worst = std::max(worst, std::abs(common::wrap_angle(f.state()[3] - truth.at(t)[3])));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_NEAR(f.state()[7], 0.5, 0.05);
}

TEST(Filter, OutOfOrderAndDuplicateStampsAreRejected) {
  TargetFilter f(preset("kf_paper_moving.yaml"));
  Vector4d y;
  y << 0, 0, -0.2, 0;
  EXPECT_EQ(f.step(1000 * kFrameNs, y), StepResult::kUpdated);
  const Vector8d s = f.state();
  const Matrix8d P = f.covariance();
  EXPECT_EQ(f.step(999 * kFrameNs, y), StepResult::kRejectedOld);
  EXPECT_EQ(f.step(1000 * kFrameNs, y), StepResult::kRejectedDuplicate);
  EXPECT_EQ(f.state(), s);
  EXPECT_EQ(f.covariance(), P);
  EXPECT_EQ(f.stats().old, 1u);
  EXPECT_EQ(f.stats().duplicate, 1u);
  EXPECT_EQ(f.step(1001 * kFrameNs, y), StepResult::kUpdated);
}

TEST(Filter, GatingRefusesATenSigmaOutlierAndAcceptsNoise) {
  auto p = preset("kf_paper_moving.yaml");
  p.gating = true;
  p.R << 0.02 * 0.02, 0.02 * 0.02, 0.02 * 0.02, 0.01 * 0.01;  // a tuning that matches the noise
  TargetFilter f(p);
  Truth truth;
  std::mt19937 rng(5);
  int k = 0;
  for (; k < 600; ++k) f.step(k * kFrameNs, noisy(truth.at(k / 60.0), rng));
  const uint64_t gated_on_noise = f.stats().gated;
  Vector4d outlier = truth.at(k / 60.0);
  outlier[0] += 10 * 0.02 * std::sqrt(2.0);  // 10 sigma of the innovation (measurement + state)
  EXPECT_EQ(f.step(k * kFrameNs, outlier), StepResult::kGated);
  EXPECT_GT(f.last_nis(), p.gate_nis);
  EXPECT_LE(gated_on_noise, 3u);  // 99.9% gate: about 0.6 of 600 by chance
  ++k;
  EXPECT_EQ(f.step(k * kFrameNs, noisy(truth.at(k / 60.0), rng)), StepResult::kUpdated);
}

TEST(Filter, PapersTinyVariancesStaySymmetricAndPositive) {
  TargetFilter f(preset("kf_paper_static.yaml"));
  std::mt19937 rng(6);
  Truth truth;
  for (int k = 0; k < 20000; ++k) {
    f.step(k * kFrameNs, (k % 7 == 0) ? std::nullopt : std::optional<Vector4d>(noisy(truth.at(0), rng)));
  }
  const Matrix8d& P = f.covariance();
  ASSERT_TRUE(P.allFinite());
  ASSERT_TRUE(f.state().allFinite());
  EXPECT_EQ((P - P.transpose()).norm(), 0.0);
  const Eigen::SelfAdjointEigenSolver<Matrix8d> eig(P);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-30);
}

TEST(Prediction, ClosedFormEqualsRepeatedSteps) {
  for (int N : {1, 2, 5, 12}) {
    auto p = preset("kf_paper_moving.yaml");
    p.N = N;
    TargetFilter f(p);
    Truth truth;
    truth.omega = 0.2;
    std::mt19937 rng(7);
    for (int k = 0; k < 300; ++k) f.step(k * kFrameNs, noisy(truth.at(k / 60.0), rng));
    Vector8d s = f.state();
    for (int i = 0; i < N; ++i) s = TargetFilter::transition(p.nominal_dt_s) * s;  // s_{k+1|k}, then N-1 more
    s[3] = common::wrap_angle(s[3]);
    EXPECT_LT((f.prediction() - s).norm(), 1e-12) << N;
    EXPECT_NEAR(f.prediction_lead_s(), N * p.nominal_dt_s, 1e-15);
    // The horizon option equals the N-step one when horizon = (N - 1) dt.
    auto q = p;
    q.horizon_s = (N - 1) * p.nominal_dt_s;
    TargetFilter g(q);
    std::mt19937 rng2(7);
    for (int k = 0; k < 300; ++k) g.step(k * kFrameNs, noisy(truth.at(k / 60.0), rng2));
    EXPECT_LT((g.prediction() - f.prediction()).norm(), 1e-12) << N;
  }
}

TEST(Filter, ResetsAfterALongGapAndCanStartFromTheFirstMeasurement) {
  auto p = preset("kf_paper_moving.yaml");
  p.init = FilterInit::kFirstMeasurement;
  p.reset_after_s = 1.0;
  TargetFilter f(p);
  EXPECT_EQ(f.step(0, std::nullopt), StepResult::kWaiting);
  Vector4d y;
  y << 2, 3, -0.2, 1;
  EXPECT_EQ(f.step(kFrameNs, y), StepResult::kUpdated);
  EXPECT_EQ(f.state().head<4>(), y);
  for (int k = 2; k < 200; ++k) f.step(k * kFrameNs, std::nullopt);  // 3.3 s without detections
  Vector4d z;
  z << -1, 1, -0.2, 0;
  f.step(200 * kFrameNs, z);
  EXPECT_EQ(f.stats().resets, 1u);
  EXPECT_EQ(f.state().head<4>(), z);
}

// A vehicle on a circle: speed v, turn rate omega, from the origin along x.
Vector8d on_circle(double v, double omega, double t) {
  Vector8d s = Vector8d::Zero();
  s << v / omega * std::sin(omega * t), v / omega * (1 - std::cos(omega * t)), -0.2,
      common::wrap_angle(omega * t), v * std::cos(omega * t), v * std::sin(omega * t), 0, omega;
  return s;
}

TEST(CoordinatedTurn, FollowsACircleExactlyAndItsStepsCompose) {
  const Vector8d start = on_circle(0.3, 0.2, 0);
  for (const double t : {0.5, 3.0, 20.0}) {
    EXPECT_LT((coordinated_turn(start, t) - on_circle(0.3, 0.2, t)).norm(), 1e-12) << t;
  }
  Vector8d stepped = start;
  for (int i = 0; i < 10; ++i) stepped = coordinated_turn(stepped, 0.3);
  EXPECT_LT((stepped - on_circle(0.3, 0.2, 3.0)).norm(), 1e-12);
  // Nearly straight (the series): the constant-velocity step.
  Vector8d straight = start;
  straight[7] = 1e-9;
  Vector8d cv = TargetFilter::transition(2.0) * straight;
  EXPECT_LT((coordinated_turn(straight, 2.0) - cv).norm(), 1e-9);
}

TEST(CoordinatedTurn, ItsJacobianIsItsDerivative) {
  for (const double omega : {0.2, -0.7, 1e-7}) {
    Vector8d s = on_circle(0.3, 0.2, 1.3);
    s[6] = 0.05;
    s[7] = omega;
    Matrix8d F;
    coordinated_turn(s, 0.1, &F);
    for (int j = 0; j < 8; ++j) {
      Vector8d d = Vector8d::Zero();
      d[j] = 1e-6;
      const Vector8d numeric = (coordinated_turn(s + d, 0.1) - coordinated_turn(s - d, 0.1)) / 2e-6;
      EXPECT_LT((F.col(j) - numeric).norm(), 1e-7) << "omega " << omega << ", column " << j;
    }
  }
}

// Both presets on a platform turning at 0.2 rad/s at 0.3 m/s, measured at 60 Hz with vision's
// noise: after the first 5 s, the position the turn model sends (its N-step prediction, at its
// lead after the capture) against the truth then, beside the constant-velocity model's.
TEST(Filter, TheTurnModelPredictsAPlatformOnACurveBetter) {
  auto rms_of = [](const FilterParams& p) {
    TargetFilter f(p);
    std::mt19937 rng(4);
    double sum = 0;
    int n = 0;
    for (int k = 0; k < 60 * 30; ++k) {
      const double t = k * kFrameNs * 1e-9;
      const Vector8d truth = on_circle(0.3, 0.2, t);
      f.step(k * kFrameNs, noisy(truth.head<4>(), rng, 0.005, 0.01));
      if (t < 5) continue;
      const Vector8d later = on_circle(0.3, 0.2, t + f.prediction_lead_s());
      sum += (f.prediction().head<2>() - later.head<2>()).squaredNorm();
      ++n;
    }
    return std::sqrt(sum / n);
  };
  const double cv = rms_of(preset("kf_agile.yaml")), ct = rms_of(preset("kf_turning.yaml"));
  std::printf("prediction RMS on the curve: constant velocity %.2f mm, coordinated turn %.2f mm\n",
              1e3 * cv, 1e3 * ct);
  EXPECT_LT(ct, 0.25 * cv);
}

TEST(FilterConfig, BadValuesAreNamed) {
  auto bad = common::Config::from_string("kf:\n  x0: [1, 2]\n", "kf.yaml");
  try {
    bad.get(filter_param_table());
    FAIL();
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'kf.x0': expected a list of 8 numbers, got 2"), std::string::npos) << e.what();
  }
  auto neg = common::Config::from_string("kf:\n  R: [0.1, 0.1, -0.1, 0.1]\n", "kf.yaml");
  EXPECT_THROW(neg.get(filter_param_table()), common::ConfigError);
  auto policy = common::Config::from_string("kf:\n  missed_detection: guess\n", "kf.yaml");
  EXPECT_THROW(policy.get(filter_param_table()), common::ConfigError);
}

}  // namespace
}  // namespace alight::ground_station::estimation
