#include "common/pose_track.hpp"

#include <algorithm>

namespace alight::common {

void PoseTrack::add(int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  samples_.push_back({t_ns, p, q.normalized()});
}

void PoseTrack::add(int64_t t_ns, const Eigen::Isometry3d& T_world_body) {
  add(t_ns, T_world_body.translation(), Eigen::Quaterniond(T_world_body.linear()));
}

void PoseTrack::sort() {
  std::stable_sort(samples_.begin(), samples_.end(),
                   [](const Sample& a, const Sample& b) { return a.t_ns < b.t_ns; });
}

std::optional<PoseTrack::Bracket> PoseTrack::bracket(int64_t t_ns) const {
  const auto after = std::lower_bound(samples_.begin(), samples_.end(), t_ns,
                                      [](const Sample& s, int64_t t) { return s.t_ns < t; });
  if (after == samples_.end()) return std::nullopt;
  if (after->t_ns == t_ns) return Bracket{&*after, &*after, 0.0};
  if (after == samples_.begin()) return std::nullopt;
  const auto before = std::prev(after);
  if (after->t_ns - before->t_ns > max_gap_ns_) return std::nullopt;
  return Bracket{
      &*before, &*after,
      static_cast<double>(t_ns - before->t_ns) / static_cast<double>(after->t_ns - before->t_ns)};
}

std::optional<Eigen::Vector3d> PoseTrack::position_at(int64_t t_ns) const {
  const auto b = bracket(t_ns);
  if (!b) return std::nullopt;
  return ((1 - b->u) * b->before->p + b->u * b->after->p).eval();
}

std::optional<Eigen::Isometry3d> PoseTrack::at(int64_t t_ns) const {
  const auto b = bracket(t_ns);
  if (!b) return std::nullopt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = b->before->q.slerp(b->u, b->after->q).toRotationMatrix();
  T.translation() = (1 - b->u) * b->before->p + b->u * b->after->p;
  return T;
}

}  // namespace alight::common
