#include "protocol/vrpn/mocap_feed.hpp"

#include <cmath>
#include <stdexcept>

namespace alight::protocol::vrpn {

MocapFeed::MocapFeed(const FeedParams& p) : params_(p), rng_(p.seed) {
  if (!(p.rate_hz > 0)) throw std::invalid_argument("mocap feed rate must be positive");
}

std::optional<FeedSample> MocapFeed::step(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!started_) {
    started_ = true;
    t0_ = t;
  }
  // Sample n is due at t0 + n / rate: the grid is counted, not summed, so it does not drift
  // however unevenly step() is called. A nanosecond of slack absorbs the caller's rounding.
  constexpr double kSlack = 1e-9;
  const double period = 1.0 / params_.rate_hz;
  if (t + kSlack < t0_ + static_cast<double>(next_) * period) return std::nullopt;
  next_ = static_cast<int64_t>(std::floor((t - t0_) / period + kSlack)) + 1;
  if (t < dropout_until_) {
    ++dropped_;
    return std::nullopt;
  }
  if (params_.dropout_probability > 0 && uniform_(rng_) < params_.dropout_probability) {
    dropout_until_ = t + std::exponential_distribution<double>(1.0 / params_.dropout_mean_s)(rng_);
    ++dropped_;
    return std::nullopt;
  }
  FeedSample s;
  s.time_s = t;
  s.p = p + params_.position_noise_m * Eigen::Vector3d(unit_(rng_), unit_(rng_), unit_(rng_));
  const Eigen::Vector3d tilt = params_.angle_noise_rad * Eigen::Vector3d(unit_(rng_), unit_(rng_), unit_(rng_));
  const double angle = tilt.norm();
  s.q = angle > 0 ? (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, tilt / angle))).normalized() : q;
  ++samples_;
  return s;
}

}  // namespace alight::protocol::vrpn
