#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "drone_app/control/land_detector.hpp"
#include "drone_app/control/vertical_speed.hpp"

namespace alight::drone_app::control {
namespace {

TEST(VerticalSpeed, IntegratesTheAccelerometerAndFollowsTheSonarRate) {
  VerticalSpeedEstimator v;
  EXPECT_FALSE(v.valid());
  v.predict(1.0, 0.1);
  EXPECT_FALSE(v.valid());  // nothing to integrate from yet
  v.reset(0.2);
  v.predict(1.0, 0.1);
  EXPECT_DOUBLE_EQ(v.vz(), 0.3);
  // Echoes 40 ms apart falling 2 cm each: 0.5 m/s down. The estimate goes there.
  for (int k = 0; k < 40; ++k) v.sonar(k * 40'000'000LL, 1.0 - 0.02 * k);
  EXPECT_NEAR(v.vz(), 0.5, 1e-3);
  v.sonar(39 * 40'000'000LL, 0.0);  // the same echo again changes nothing
  EXPECT_NEAR(v.vz(), 0.5, 1e-3);
}

TEST(VerticalSpeed, ASurfaceStepUnderTheSonarIsNotASpeed) {
  VerticalSpeedEstimator v;
  v.reset(0.0);
  v.sonar(0, 1.2);
  v.sonar(40'000'000, 1.0);  // the plate's 20 cm edge passed under the drone: 5 m/s
  EXPECT_DOUBLE_EQ(v.vz(), 0.0);
  v.sonar(400'000'000, 0.9);  // and echoes too far apart are not differenced
  EXPECT_DOUBLE_EQ(v.vz(), 0.0);
}

// A sonar echoing every 5 ms with 5 mm of noise, falling at 0.5 m/s. Differenced echo to
// echo, the rates had 1.4 m/s of noise, the cut at 3 m/s took more of their upper tail than of
// the lower, and the estimate sat some 0.1 m/s slow: the simulated blind descent sped up to
// 0.56 m/s against its 0.4. Over the 40 ms baseline the estimate is the true rate.
TEST(VerticalSpeed, AFastNoisySonarGivesAnUnbiasedRate) {
  VerticalSpeedEstimator v;
  v.reset(0.5);
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.005);
  double sum = 0;
  int n = 0;
  for (int k = 0; k < 4000; ++k) {  // 20 s
    v.predict(0.0, 0.005);
    v.sonar(k * 5'000'000LL, 20.0 - 0.5 * k * 0.005 + noise(rng));
    if (k >= 400) {
      sum += v.vz();
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0.5, 0.02);
}

// Echo stamps from the ends of int64 (the flight core fuzz target found their difference
// overflowing): no speed, no undefined behaviour.
TEST(VerticalSpeed, EchoStampsFarApartAreNotDifferenced) {
  VerticalSpeedEstimator v;
  v.reset(0.1);
  v.sonar(std::numeric_limits<int64_t>::min() + 1, 1.0);
  v.sonar(std::numeric_limits<int64_t>::max(), 0.5);
  EXPECT_DOUBLE_EQ(v.vz(), 0.1);
}

TEST(LandDetector, RestAtLowThrustForItsHoldTimeOnly) {
  LandDetector d;
  LandDetector::Sample hover;  // about its weight, still: flying
  for (int k = 0; k < 400; ++k) EXPECT_FALSE(d.update(hover, 0.005));
  LandDetector::Sample falling;  // low thrust in the air: the accelerometer reads little
  falling.thrust_fraction = 0.5;
  falling.specific_force = 0.5 * 9.81;
  for (int k = 0; k < 400; ++k) EXPECT_FALSE(d.update(falling, 0.005));
  LandDetector::Sample resting;  // low thrust, and the ground holds it up
  resting.thrust_fraction = 0.5;
  resting.vz_known = true;
  resting.vz_mps = 0.02;
  for (int k = 0; k < 199; ++k) EXPECT_FALSE(d.update(resting, 0.005)) << k;
  EXPECT_TRUE(d.update(resting, 0.005));
  LandDetector::Sample sinking = resting;  // still descending: not yet
  sinking.vz_mps = 0.3;
  EXPECT_FALSE(d.update(sinking, 0.005));
}

}  // namespace
}  // namespace alight::drone_app::control
