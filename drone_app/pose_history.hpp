#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "drone_app/hal/hal.hpp"

namespace alight::drone_app {

// The drone's last mocap poses, so that an image can be sent with the pose of the instant it
// shows rather than with whichever pose came last: a camera stamps its images late by a fixed
// amount (a V4L2 buffer at the end of its readout), which `ground_station calibrate-rig`
// measures against the poses' arrival. A fixed ring: the control loop adds to it and must
// not allocate.
// Two poses further apart than this leave the instants between them without one: the body
// was lost in between, and a pose drawn across the gap would be made up.
inline constexpr int64_t kMaxPoseGapNs = 100'000'000;

class PoseHistory {
 public:
  static constexpr size_t kCapacity = 128;  // over a second at 120 Hz, 0.35 s at 360 Hz

  // A pose newer than the newest kept; an older or the same one again is left out (the loop
  // reads the newest pose at each cycle, the same until the next one comes).
  void add(const hal::PoseSample& pose);

  // The pose at t_ns, between the two either side of it: position and velocity in proportion,
  // the attitude by slerp. After the newest, the newest (nothing later is known yet). None
  // before the oldest kept, or where the two either side are more than max_gap_ns apart (the
  // body was lost in between: there is no pose of that instant).
  std::optional<hal::PoseSample> at(int64_t t_ns, int64_t max_gap_ns) const;

  size_t size() const { return size_; }

 private:
  const hal::PoseSample& nth(size_t i) const {
    return ring_[(head_ + i) % kCapacity];
  }  // 0: the oldest

  std::array<hal::PoseSample, kCapacity> ring_{};
  size_t head_ = 0, size_ = 0;
};

}  // namespace alight::drone_app
