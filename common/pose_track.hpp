#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

namespace alight::common {

// One rigid body's mocap samples on one timeline, interpolated: the position linearly, the
// attitude by slerp; nothing outside the samples or across a gap longer than max_gap_ns (a
// dropout is not bridged by a straight line).
class PoseTrack {
 public:
  explicit PoseTrack(int64_t max_gap_ns = 100'000'000) : max_gap_ns_(max_gap_ns) {}
  void add(int64_t t_ns, const Eigen::Vector3d& p,
           const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity());
  void add(int64_t t_ns, const Eigen::Isometry3d& T_world_body);
  void sort();  // before at(), once every sample is in
  std::optional<Eigen::Isometry3d> at(int64_t t_ns) const;
  std::optional<Eigen::Vector3d> position_at(int64_t t_ns) const;  // the same, the position alone
  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }

 private:
  struct Sample {
    int64_t t_ns;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };
  // The samples on either side of t and t's share of the way between them (the same sample
  // twice, at 0, where t is one's time).
  struct Bracket {
    const Sample *before, *after;
    double u;
  };
  std::optional<Bracket> bracket(int64_t t_ns) const;

  int64_t max_gap_ns_;
  std::vector<Sample> samples_;
};

}  // namespace alight::common
