#include "drone_app/platform/sim/in_process_mocap.hpp"

#include <cmath>

#include "protocol/vrpn/wire.hpp"

namespace alight::drone_app::sim_platform {

namespace vrpn = protocol::vrpn;

namespace {

constexpr int32_t kPosQuatTypeId = 1;  // our id for the report type, as a server picks one

void feed(vrpn::ClientSession& s, const std::vector<uint8_t>& bytes, int64_t now_ns) {
  const vrpn::Header h = vrpn::read_header(bytes);
  s.on_message(h, std::span<const uint8_t>(bytes).subspan(vrpn::kHeaderSize, h.payload_size()), now_ns);
}

}  // namespace

InProcessMocap::InProcessMocap(const std::vector<vrpn::BodySpec>& bodies,
                               const vrpn::AxisTransform& axes, double velocity_tau_s,
                               double latency_s, double epoch_s, double latency_jitter_s,
                               uint32_t seed)
    : bodies_(bodies),
      to_mocap_(axes.inverse()),
      session_(bodies, axes, velocity_tau_s),
      delay_(latency_s, latency_jitter_s, seed),
      epoch_s_(epoch_s),
      latest_(bodies.size()) {
  // What the server says first: its senders (one per body) and the report type.
  std::vector<uint8_t> m;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    m.clear();
    vrpn::append_message(m, 0, 0, static_cast<int32_t>(i + 1), vrpn::kSenderDescription, seq_++,
                         vrpn::description_payload(bodies_[i].tracker));
    feed(session_, m, 0);
  }
  m.clear();
  vrpn::append_message(m, 0, 0, kPosQuatTypeId, vrpn::kTypeDescription, seq_++, vrpn::description_payload(vrpn::kPosQuatType));
  feed(session_, m, 0);
}

void InProcessMocap::push(size_t body, const vrpn::FeedSample& s) {
  vrpn::TrackerPayload t;
  t.sensor = bodies_[body].sensor;
  t.vec = to_mocap_.position(s.p);
  t.q = to_mocap_.attitude(s.q);
  const double sec = std::floor(s.time_s);
  Pending p{delay_.due(s.time_s), {}};
  vrpn::append_message(p.bytes, static_cast<uint32_t>(sec), static_cast<uint32_t>((s.time_s - sec) * 1e6),
                       static_cast<int32_t>(body + 1), kPosQuatTypeId, seq_++, vrpn::pos_quat_payload(t));
  pending_.push_back(std::move(p));
}

void InProcessMocap::deliver(double now_s) {
  while (!pending_.empty() && pending_.front().due_s <= now_s + 1e-12) {
    const vrpn::Header h = vrpn::read_header(pending_.front().bytes);
    const auto payload = std::span<const uint8_t>(pending_.front().bytes).subspan(vrpn::kHeaderSize, h.payload_size());
    if (auto pose = session_.on_message(h, payload, static_cast<int64_t>(std::llround((pending_.front().due_s + epoch_s_) * 1e9)))) {
      latest_[pose->body] = *pose;
      if (on_pose_) on_pose_(*pose);
    }
    pending_.pop_front();
  }
}

}  // namespace alight::drone_app::sim_platform
