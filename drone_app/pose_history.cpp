#include "drone_app/pose_history.hpp"

namespace alight::drone_app {

void PoseHistory::add(const hal::PoseSample& pose) {
  if (size_ > 0 && pose.time_ns <= nth(size_ - 1).time_ns) return;
  if (size_ < kCapacity) {
    ring_[(head_ + size_++) % kCapacity] = pose;
    return;
  }
  ring_[head_] = pose;
  head_ = (head_ + 1) % kCapacity;
}

std::optional<hal::PoseSample> PoseHistory::at(int64_t t_ns, int64_t max_gap_ns) const {
  if (size_ == 0 || t_ns < nth(0).time_ns) return std::nullopt;
  if (t_ns >= nth(size_ - 1).time_ns) return nth(size_ - 1);
  // The first pose after t: the ring is in time order.
  size_t lo = 0, hi = size_ - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    (nth(mid).time_ns <= t_ns ? lo : hi) = mid;
  }
  const auto& a = nth(lo);
  const auto& b = nth(hi);
  if (b.time_ns - a.time_ns > max_gap_ns) return std::nullopt;
  const double f =
      static_cast<double>(t_ns - a.time_ns) / static_cast<double>(b.time_ns - a.time_ns);
  hal::PoseSample out;
  out.time_ns = t_ns;
  out.p_world_body = a.p_world_body + f * (b.p_world_body - a.p_world_body);
  out.q_world_body = a.q_world_body.slerp(f, b.q_world_body);
  out.velocity_valid = a.velocity_valid && b.velocity_valid;
  out.v_world_body = a.v_world_body + f * (b.v_world_body - a.v_world_body);
  return out;
}

}  // namespace alight::drone_app
