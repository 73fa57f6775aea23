#include "ground_station/estimation/stamp_offset.hpp"

#include <cmath>
#include <limits>

namespace alight::ground_station::estimation {

namespace {
// Images further apart than this are not differenced: the bodies were lost in between.
constexpr int64_t kMaxGapNs = 500'000'000;
}  // namespace

StampOffsetEstimator::Warning StampOffsetEstimator::update(const PairedImage& image) {
  if (!recent_.empty() && (image.stamp_ns <= recent_.back().stamp_ns ||
                           image.stamp_ns - recent_.back().stamp_ns > kMaxGapNs)) {
    recent_.clear();
  }
  recent_.push_back(image);
  const int64_t span_ns = static_cast<int64_t>(p_.difference_s * 1e9);
  // The newest image at least the span before this one, and none older.
  while (recent_.size() > 2 && image.stamp_ns - recent_[1].stamp_ns >= span_ns) recent_.pop_front();
  const PairedImage& before = recent_.front();
  const double dt = static_cast<double>(image.stamp_ns - before.stamp_ns) * 1e-9;
  if (dt * 1e9 < static_cast<double>(span_ns)) return Warning::kNone;
  const Eigen::AngleAxisd turn(image.q_drone * before.q_drone.inverse());
  const Eigen::Vector3d omega = turn.axis() * (turn.angle() / dt);
  const Eigen::Vector3d v_platform = (image.p_platform - before.p_platform) / dt;
  const Eigen::Vector3d j =
      image.v_drone + omega.cross(image.p_marker - image.p_drone) - v_platform;
  add(image.stamp_ns, image.p_marker - image.p_platform, j);

  Warning now = Warning::kNone;
  if (const auto s = settled()) {
    if (!first_) first_ = s->offset_s;
    if (std::abs(s->offset_s) > p_.warn_offset_s) {
      now = Warning::kOff;
    } else if (std::abs(s->offset_s - *first_) > p_.warn_drift_s) {
      now = Warning::kDrifting;
    }
  }
  const Warning said = now != warned_ ? now : Warning::kNone;
  warned_ = now;
  return said;
}

void StampOffsetEstimator::add(int64_t t_ns, const Eigen::Vector3d& r, const Eigen::Vector3d& j) {
  if (samples_ > 0) {
    const double keep = std::exp(-static_cast<double>(t_ns - last_ns_) * 1e-9 / p_.time_constant_s);
    w_ *= keep;
    jj_ *= keep;
    jr_ *= keep;
    rr_ *= keep;
    j_ *= keep;
    r_ *= keep;
  }
  last_ns_ = t_ns;
  w_ += 1;
  jj_ += j.squaredNorm();
  jr_ += j.dot(r);
  rr_ += r.squaredNorm();
  j_ += j;
  r_ += r;
  ++samples_;
}

std::optional<StampOffset> StampOffsetEstimator::current() const {
  if (samples_ < 2) return std::nullopt;
  // About the means: the intercepts take the fixed offsets.
  const double cjj = jj_ - j_.squaredNorm() / w_;
  const double cjr = jr_ - j_.dot(r_) / w_;
  const double crr = rr_ - r_.squaredNorm() / w_;
  if (!(cjj > 1e-12)) return std::nullopt;
  StampOffset s;
  s.offset_s = cjr / cjj;
  s.samples = samples_;
  // From the scatter about the fit, three residuals an image, four values fitted; the images'
  // errors are taken as independent, which they are not quite (the figure is optimistic).
  const double dof = 3 * w_ - 4;
  const double scatter = dof > 0 ? std::max(0.0, crr - s.offset_s * cjr) / dof : 0;
  s.sigma_s = dof > 0 ? std::sqrt(scatter / cjj) : std::numeric_limits<double>::infinity();
  return s;
}

std::optional<StampOffset> StampOffsetEstimator::settled() const {
  const auto s = current();
  if (!s || s->samples < p_.min_samples || !(s->sigma_s <= p_.settled_sigma_s)) return std::nullopt;
  return s;
}

}  // namespace alight::ground_station::estimation
