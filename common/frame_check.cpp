#include "common/frame_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/median.hpp"
#include "common/quaternion.hpp"

namespace alight::common {

std::string FrameAgreement::text() const {
  // To the centimetre and the degree shown, without a "-0.00" for what rounds to nothing.
  const auto shown = [](double v, double unit) {
    const double r = std::round(v / unit) * unit;
    return r == 0 ? 0.0 : r;
  };
  char buf[160];
  if (!known) {
    std::snprintf(buf, sizeof buf, "not known yet (%zu poses of both)", pairs);
  } else {
    std::snprintf(buf, sizeof buf,
                  "%.2f m (x %+.2f, y %+.2f, z %+.2f) and %.0f deg apart over %zu poses",
                  shown(offset_m.norm(), 0.01), shown(offset_m.x(), 0.01),
                  shown(offset_m.y(), 0.01), shown(offset_m.z(), 0.01), shown(yaw_deg, 1), pairs);
  }
  return buf;
}

void FrameCheck::mocap(int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!mocap_.empty() && t_ns <= mocap_.back().t_ns) return;
  mocap_.push_back({t_ns, p, yaw_of(q)});
  const int64_t keep = static_cast<int64_t>(config_.window_s * 1e9);
  while (mocap_.front().t_ns < t_ns - keep) mocap_.pop_front();
}

void FrameCheck::autopilot(int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  // The mocap's are in time order: the nearest is the first at or after t_ns, or the one before.
  const auto after = std::lower_bound(mocap_.begin(), mocap_.end(), t_ns,
                                      [](const Sample& s, int64_t t) { return s.t_ns < t; });
  const Sample* nearest = after != mocap_.end() ? &*after : nullptr;
  if (after != mocap_.begin() && (!nearest || t_ns - std::prev(after)->t_ns < nearest->t_ns - t_ns))
    nearest = &*std::prev(after);
  if (!nearest ||
      std::abs(nearest->t_ns - t_ns) > static_cast<int64_t>(config_.max_pair_gap_s * 1e9))
    return;
  pairs_.push_back({t_ns, p - nearest->p, wrap_angle(yaw_of(q) - nearest->yaw)});
  const int64_t keep = static_cast<int64_t>(config_.window_s * 1e9);
  while (pairs_.front().t_ns < t_ns - keep) pairs_.pop_front();
}

FrameAgreement FrameCheck::agreement() const {
  FrameAgreement a;
  a.pairs = pairs_.size();
  if (pairs_.size() < config_.min_pairs) return a;
  std::vector<double> dx, dy, dz, dyaw;
  for (const auto& p : pairs_) {
    dx.push_back(p.dp.x());
    dy.push_back(p.dp.y());
    dz.push_back(p.dp.z());
    dyaw.push_back(p.dyaw);
  }
  a.offset_m = Eigen::Vector3d(median(std::move(dx)), median(std::move(dy)), median(std::move(dz)));
  a.yaw_deg = median(std::move(dyaw)) * 180 / M_PI;
  a.known = true;
  a.agree = a.offset_m.norm() <= config_.max_offset_m && std::abs(a.yaw_deg) <= config_.max_yaw_deg;
  return a;
}

}  // namespace alight::common
