#include "protocol/mavlink/autopilot_pose.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

namespace alight::protocol::mavlink {

namespace {

constexpr uint8_t kFrameLocalNed = 1;  // MAV_FRAME_LOCAL_NED
constexpr uint8_t kFrameBodyFrd = 12;  // MAV_FRAME_BODY_FRD
constexpr int64_t kAttitudesKeptNs = 1'000'000'000;
constexpr uint16_t kCmdSetMessageInterval = 511;  // MAV_CMD_SET_MESSAGE_INTERVAL

// MAV_RESULT's names (common.xml), for the refusal said to the operator.
std::string result_name(uint8_t r) {
  static const char* names[] = {"ACCEPTED", "TEMPORARILY_REJECTED", "DENIED",   "UNSUPPORTED",
                                "FAILED",   "IN_PROGRESS",          "CANCELLED"};
  return r < std::size(names) ? std::string("MAV_RESULT_") + names[r]
                              : "MAV_RESULT " + std::to_string(r);
}

// The autopilot's boot time (ns) on our clock; arrival until the clock is known, and never
// later than arrival: a clock estimate a little off must not put a pose ahead of the moment it
// came.
int64_t local_time(int64_t autopilot_ns, int64_t now_ns, const ClockSync& clock) {
  if (!clock.valid()) return now_ns;
  return std::min(now_ns, clock.to_local_time(autopilot_ns));
}

bool finite(std::initializer_list<float> v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

// A unit quaternion from w, x, y, z as sent; none where it is not finite or not near a rotation.
std::optional<Eigen::Quaterniond> rotation(float w, float x, float y, float z) {
  if (!finite({w, x, y, z})) return std::nullopt;
  const Eigen::Quaterniond q(w, x, y, z);
  if (std::abs(q.norm() - 1) > 0.01) return std::nullopt;
  return q.normalized();
}

}  // namespace

AutopilotPose::AutopilotPose(const AutopilotPoseConfig& config)
    : config_(config),
      world_from_local_(
          Eigen::AngleAxisd(-config.world_yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())) {}

bool AutopilotPose::on_frame(const Frame& f, const Message& m, int64_t now_ns,
                             const ClockSync& autopilot_clock) {
  if (f.component_id != config_.autopilot_component_id) return false;
  const uint64_t poses = stats_.poses;
  if (const auto* a = std::get_if<AttitudeQuaternion>(&m)) {
    on_attitude(*a);
  } else if (const auto* p = std::get_if<LocalPositionNed>(&m)) {
    on_position(*p, now_ns, autopilot_clock);
  } else if (const auto* o = std::get_if<Odometry>(&m)) {
    on_odometry(*o, now_ns, autopilot_clock);
  } else if (const auto* k = std::get_if<CommandAck>(&m);
             k && k->command == kCmdSetMessageInterval) {
    on_ack(*k);
  } else {
    return false;
  }
  if (stats_.poses != poses) last_pose_arrival_ns_ = now_ns;
  return true;
}

std::vector<AutopilotPoseSample> AutopilotPose::take() { return std::exchange(taken_, {}); }

std::vector<CommandLong> AutopilotPose::stream_requests(int64_t now_ns, uint8_t target_system) {
  if (first_asked_ns_ < 0) first_asked_ns_ = now_ns;
  const int64_t every = static_cast<int64_t>(config_.request_every_s * 1e9);
  const int64_t quiet_since = last_pose_arrival_ns_ >= 0 ? last_pose_arrival_ns_ : first_asked_ns_;
  if (!refusal_.empty() || now_ns - quiet_since < every ||
      (last_request_ns_ >= 0 && now_ns - last_request_ns_ < every)) {
    return {};
  }
  last_request_ns_ = now_ns;
  std::vector<CommandLong> out;
  for (const auto& [id, hz] :
       {std::pair{LocalPositionNed::kId, 30.0}, std::pair{AttitudeQuaternion::kId, 50.0}}) {
    CommandLong c;
    c.command = kCmdSetMessageInterval;
    c.param[0] = static_cast<float>(id);
    c.param[1] = static_cast<float>(1e6 / hz);  // the interval, us
    c.target_system = target_system;
    c.target_component = config_.autopilot_component_id;
    out.push_back(c);
    ++stats_.stream_requests;
  }
  return out;
}

void AutopilotPose::on_ack(const CommandAck& a) {
  constexpr uint8_t kAccepted = 0, kTemporarilyRejected = 1, kInProgress = 5;
  if (a.result == kAccepted) {
    ++stats_.streams_accepted;
  } else if (a.result != kTemporarilyRejected && a.result != kInProgress) {
    refusal_ = result_name(a.result);
  }
}

void AutopilotPose::on_attitude(const AttitudeQuaternion& a) {
  const auto q = rotation(a.q1, a.q2, a.q3, a.q4);
  if (!q) {
    ++stats_.refused;
    return;
  }
  const int64_t t = static_cast<int64_t>(a.time_boot_ms) * 1'000'000;
  // A restarted autopilot's clock starts again: what came before is of another boot.
  if (!attitudes_.empty() && t < attitudes_.back().t_ns) attitudes_.clear();
  attitudes_.push_back({t, *q});
  while (attitudes_.front().t_ns < t - kAttitudesKeptNs) attitudes_.pop_front();
}

void AutopilotPose::on_position(const LocalPositionNed& p, int64_t now_ns, const ClockSync& clock) {
  if (!finite({p.x, p.y, p.z, p.vx, p.vy, p.vz})) {
    ++stats_.refused;
    return;
  }
  const int64_t t = static_cast<int64_t>(p.time_boot_ms) * 1'000'000;
  const int64_t gap = static_cast<int64_t>(config_.max_attitude_gap_s * 1e9);
  // The attitude at the position's instant: between the two that bracket it, or the nearest.
  const auto after = std::lower_bound(attitudes_.begin(), attitudes_.end(), t,
                                      [](const Attitude& a, int64_t at) { return a.t_ns < at; });
  std::optional<Eigen::Quaterniond> q;
  if (after != attitudes_.end() && after != attitudes_.begin() &&
      after->t_ns - std::prev(after)->t_ns <= 2 * gap) {
    const auto& before = *std::prev(after);
    const double s =
        after->t_ns == before.t_ns
            ? 0.0
            : static_cast<double>(t - before.t_ns) / static_cast<double>(after->t_ns - before.t_ns);
    q = before.q.slerp(s, after->q);
  } else if (after != attitudes_.end() && after->t_ns - t <= gap) {
    q = after->q;
  } else if (after != attitudes_.begin() && t - std::prev(after)->t_ns <= gap) {
    q = std::prev(after)->q;
  }
  if (!q) {
    ++stats_.unpaired;
    return;
  }
  add(local_time(t, now_ns, clock), Eigen::Vector3d(p.x, p.y, p.z), *q,
      Eigen::Vector3d(p.vx, p.vy, p.vz));
}

void AutopilotPose::on_odometry(const Odometry& o, int64_t now_ns, const ClockSync& clock) {
  const auto q = rotation(o.q[0], o.q[1], o.q[2], o.q[3]);
  const bool velocity_frame_known =
      o.child_frame_id == kFrameBodyFrd || o.child_frame_id == kFrameLocalNed;
  if (o.frame_id != kFrameLocalNed || !velocity_frame_known || !q ||
      !finite({o.x, o.y, o.z, o.vx, o.vy, o.vz})) {
    ++stats_.refused;
    return;
  }
  Eigen::Vector3d v(o.vx, o.vy, o.vz);
  if (o.child_frame_id == kFrameBodyFrd) v = *q * v;  // as PX4 sends it: in the body's axes
  add(local_time(static_cast<int64_t>(o.time_usec) * 1000, now_ns, clock),
      Eigen::Vector3d(o.x, o.y, o.z), *q, v);
}

void AutopilotPose::add(int64_t time_ns, const Eigen::Vector3d& p_local,
                        const Eigen::Quaterniond& q_local_body, const Eigen::Vector3d& v_local) {
  AutopilotPoseSample s;
  s.time_ns = time_ns;
  s.p_world_body = world_from_local_ * p_local;
  s.q_world_body = (world_from_local_ * q_local_body).normalized();
  s.v_world_body = world_from_local_ * v_local;
  // Kept for a taker that is late, not for one that never comes.
  if (taken_.size() >= 256) taken_.erase(taken_.begin());
  taken_.push_back(s);
  latest_ = s;
  ++stats_.poses;
}

}  // namespace alight::protocol::mavlink
