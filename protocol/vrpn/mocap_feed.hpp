#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <random>

namespace alight::protocol::vrpn {

// How a simulated motion-capture system degrades the truth before its server sends it.
struct FeedParams {
  double rate_hz = 120;               // samples per second (Motive's default is 120)
  double position_noise_m = 0.0005;   // standard deviation of each position axis
  double angle_noise_rad = 0.002;     // standard deviation of each small-angle axis
  double dropout_probability = 0;     // chance that a due sample starts a dropout
  double dropout_mean_s = 0.1;        // mean length of a dropout (exponential)
  uint32_t seed = 1;
};

struct FeedSample {
  double time_s = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

// Pure and deterministic for a seed: fed the true pose at any rate at least rate_hz, it
// answers a noisy sample when one is due and none while a dropout lasts.
class MocapFeed {
 public:
  explicit MocapFeed(const FeedParams& p);
  std::optional<FeedSample> step(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

  uint64_t samples() const { return samples_; }
  uint64_t dropped() const { return dropped_; }

 private:
  FeedParams params_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  bool started_ = false;
  double t0_ = 0;
  int64_t next_ = 0;
  double dropout_until_ = -1;
  uint64_t samples_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace alight::protocol::vrpn
