#include "protocol/vrpn/client_session.hpp"

#include <cmath>

namespace alight::protocol::vrpn {

namespace {
// A server velocity older than this (server time) is not used for a new pose.
constexpr double kServerVelocityMaxAge = 0.5;
// Nor one stamped later than the pose by more than this: it would be "fresh" for ever.
constexpr double kServerVelocityMaxLead = 0.05;
// Bounds of a pose or velocity of anything tracked in a lab, m and m/s.
constexpr double kMaxPositionM = 1e4;
constexpr double kMaxSpeedMps = 100;
// Positions further apart than this in time are not differenced (a dropout, a restart).
constexpr double kMaxDifferenceInterval = 0.5;
// Seconds from stamp a to stamp b, exact to the microsecond.
double interval(const Header& a, const Header& b) {
  return static_cast<double>(static_cast<int64_t>(b.sec) - static_cast<int64_t>(a.sec)) +
         static_cast<double>(static_cast<int64_t>(b.usec) - static_cast<int64_t>(a.usec)) * 1e-6;
}
}  // namespace

ClientSession::ClientSession(std::vector<BodySpec> bodies, AxisTransform axes, double velocity_tau_s)
    : bodies_(std::move(bodies)), axes_(axes), tau_(velocity_tau_s), tracks_(bodies_.size()) {}

void ClientSession::reset() {
  senders_.clear();
  types_.clear();
  tracks_.assign(bodies_.size(), Track{});
}

int ClientSession::body_of(const std::string& tracker, int32_t sensor) const {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].tracker == tracker && bodies_[i].sensor == sensor) return static_cast<int>(i);
  }
  return -1;
}

std::optional<BodyPose> ClientSession::on_message(const Header& h, std::span<const uint8_t> payload, int64_t now_ns,
                                                  std::error_code* error) {
  ++stats_.messages;
  auto fail = [&](Errc e) -> std::optional<BodyPose> {
    ++stats_.malformed;
    if (error) *error = e;
    return std::nullopt;
  };
  if (h.type == kSenderDescription || h.type == kTypeDescription) {
    auto name = parse_description(payload);
    if (!name) return fail(Errc::kBadDescription);
    auto& table = h.type == kSenderDescription ? senders_ : types_;
    if (name->size() > kMaxNameBytes || (table.size() >= kMaxIds && !table.count(h.sender))) {
      ++stats_.names_dropped;
      if (error) *error = Errc::kNameBeyondBounds;
      return std::nullopt;
    }
    table[h.sender] = std::move(*name);
    return std::nullopt;
  }
  if (h.type < 0) {
    ++stats_.ignored_types;  // UDP description, log description, disconnect: nothing for us
    return std::nullopt;
  }
  const auto type = types_.find(h.type);
  if (type == types_.end()) {
    ++stats_.unknown_type;
    return std::nullopt;
  }
  const bool is_pose = type->second == kPosQuatType;
  const bool is_velocity = type->second == kVelocityType;
  if (!is_pose && !is_velocity) {
    ++stats_.ignored_types;
    return std::nullopt;
  }
  const auto sender = senders_.find(h.sender);
  if (sender == senders_.end()) {
    ++stats_.unknown_sender;
    return std::nullopt;
  }
  const auto t = is_pose ? parse_pos_quat(payload) : parse_velocity(payload);
  if (!t) return fail(Errc::kBadPayload);
  const int body = body_of(sender->second, t->sensor);
  if (body < 0) {
    ++stats_.other_devices;
    return std::nullopt;
  }
  Track& tr = tracks_[static_cast<size_t>(body)];
  if (is_velocity) {
    if (!(axes_.vector(t->vec).cwiseAbs().maxCoeff() <= kMaxSpeedMps)) return fail(Errc::kValueBeyondBounds);
    tr.v_server = axes_.vector(t->vec);
    tr.v_server_time = h;
    return std::nullopt;
  }
  // Servers send unit quaternions; one far from unit (its square could even overflow) is
  // broken, not a rotation. Positions past kMaxPositionM are not of anything in a lab.
  if (!t->q.coeffs().allFinite() || !t->vec.allFinite() || t->q.norm() < 0.5 || t->q.norm() > 2.0) {
    return fail(Errc::kValueBeyondBounds);
  }
  if (!(axes_.position(t->vec).cwiseAbs().maxCoeff() <= kMaxPositionM)) return fail(Errc::kValueBeyondBounds);
  ++stats_.reports;
  BodyPose pose;
  pose.body = static_cast<size_t>(body);
  pose.p_world = axes_.position(t->vec);
  // Servers send unit quaternions as doubles; only a visibly off one is rescaled, so the
  // server's values otherwise reach us exactly.
  Eigen::Quaterniond q = t->q;
  if (std::abs(q.squaredNorm() - 1.0) > 1e-9) q.normalize();
  pose.q_world_body = axes_.attitude(q);
  pose.receive_time_ns = now_ns;
  pose.server_time_s = h.time_s();
  if (tr.have_prev) {
    const double dt = interval(tr.t_prev, h);
    if (dt > 0 && dt < kMaxDifferenceInterval) {
      const Eigen::Vector3d v_raw = (pose.p_world - tr.p_prev) / dt;
      const double alpha = tr.v_est_valid ? dt / (tau_ + dt) : 1.0;
      tr.v_est += alpha * (v_raw - tr.v_est);
      // A jump over a microsecond is no speed: the estimate starts again.
      tr.v_est_valid = tr.v_est.cwiseAbs().maxCoeff() <= kMaxSpeedMps;
      if (!tr.v_est_valid) tr.v_est.setZero();
    } else if (dt >= kMaxDifferenceInterval || dt < 0) {
      tr.v_est_valid = false;
    }
  }
  tr.have_prev = true;
  tr.p_prev = pose.p_world;
  tr.t_prev = h;
  const double v_age = tr.v_server ? interval(tr.v_server_time, h) : 0;
  if (tr.v_server && (v_age > kServerVelocityMaxAge || v_age < -kServerVelocityMaxLead)) {
    ++stats_.stale_velocity;
    tr.v_server.reset();
  }
  if (tr.v_server) {
    pose.v_world = *tr.v_server;
    pose.velocity_valid = pose.velocity_from_server = true;
  } else if (tr.v_est_valid) {
    pose.v_world = tr.v_est;
    pose.velocity_valid = true;
  }
  return pose;
}

}  // namespace alight::protocol::vrpn
