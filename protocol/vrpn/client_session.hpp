#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "protocol/vrpn/mocap_types.hpp"
#include "protocol/vrpn/wire.hpp"

namespace alight::protocol::vrpn {

struct ClientSessionStats {
  uint64_t messages = 0;
  uint64_t reports = 0;            // tracker messages of our bodies
  uint64_t other_devices = 0;      // tracker messages of devices or sensors we did not ask for
  uint64_t unknown_sender = 0;     // a sender id never described: ignored
  uint64_t unknown_type = 0;       // a type id never described: ignored
  uint64_t ignored_types = 0;      // described, but not a type we use (pings, text, ...)
  uint64_t malformed = 0;          // descriptions or tracker payloads that do not parse
  uint64_t names_dropped = 0;      // descriptions past kMaxNameBytes or kMaxIds: not kept
  uint64_t stale_velocity = 0;     // server velocities stamped after the pose, or too old: not used
};

// VRPN's own bounds (vrpn_CNAME_LENGTH, vrpn_CONNECTION_MAX_SENDERS and _TYPES): a server
// that describes more, or longer, names is not a VRPN server, and the tables never grow past.
inline constexpr size_t kMaxNameBytes = 99;  // 100 with the terminating NUL
inline constexpr size_t kMaxIds = 2000;      // per direction: sender ids, type ids

// What a VRPN client makes of the server's messages, with no sockets: it keeps
// the server's sender and type names (which may be described at any time, and may be
// re-described), picks out Pos_Quat and Velocity reports of the configured bodies, turns
// them into our world frame, and estimates a velocity when the server sends none.
class ClientSession {
 public:
  // velocity_tau_s: time constant of the low-pass on finite-difference velocities.
  ClientSession(std::vector<BodySpec> bodies, AxisTransform axes, double velocity_tau_s = 0.05);

  // A new connection: the server's ids start over. Velocity history is dropped too.
  void reset();

  // One message from the server, received at now_ns on our clock. A report of one of our
  // bodies gives its pose; malformed input is counted and gives an error.
  std::optional<BodyPose> on_message(const Header& h, std::span<const uint8_t> payload, int64_t now_ns,
                                     std::error_code* error = nullptr);

  const ClientSessionStats& stats() const { return stats_; }
  const std::vector<BodySpec>& bodies() const { return bodies_; }

 private:
  struct Track {
    bool have_prev = false;
    Eigen::Vector3d p_prev = Eigen::Vector3d::Zero();
    Header t_prev;  // its sec and usec: a stamp near 1.7e9 s as one double keeps only ~0.2 us
    Eigen::Vector3d v_est = Eigen::Vector3d::Zero();
    bool v_est_valid = false;
    std::optional<Eigen::Vector3d> v_server;
    Header v_server_time;
  };
  int body_of(const std::string& tracker, int32_t sensor) const;

  std::vector<BodySpec> bodies_;
  AxisTransform axes_;
  double tau_;
  std::map<int32_t, std::string> senders_;
  std::map<int32_t, std::string> types_;
  std::vector<Track> tracks_;
  ClientSessionStats stats_;
};

}  // namespace alight::protocol::vrpn
