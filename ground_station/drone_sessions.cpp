#include "ground_station/drone_sessions.hpp"

namespace alight::ground_station {

std::optional<protocol::SessionId> DroneSessions::drone_ready(protocol::SessionId session, const std::string& drone_id) {
  const std::string id = drone_id.empty() ? "?" : drone_id;
  std::optional<protocol::SessionId> older;
  for (const auto& [s, name] : drones_) {
    if (name == id && s != session) older = s;
  }
  drones_[session] = id;
  return older;
}

std::vector<DroneSessions::Forward> DroneSessions::lost(protocol::SessionId session) {
  std::vector<Forward> out;
  consoles_.erase(session);
  const auto it = drones_.find(session);
  for (auto p = pending_.begin(); p != pending_.end();) {
    if (p->second.drone == session || p->second.console == session) {
      if (p->second.drone == session && consoles_.count(p->second.console)) {
        out.push_back({p->second.console,
                       {p->second.console_id, p->second.kind, false,
                        "the drone's session was lost before it answered" +
                            (it != drones_.end() ? " (drone " + it->second + ")" : std::string())}});
      }
      p = pending_.erase(p);
    } else {
      ++p;
    }
  }
  if (it != drones_.end()) drones_.erase(it);
  return out;
}

std::string DroneSessions::name(protocol::SessionId s) const {
  const auto it = drones_.find(s);
  return it == drones_.end() ? "?" : it->second;
}

std::variant<DroneSessions::Send, protocol::CommandAck> DroneSessions::route(protocol::SessionId console,
                                                                            const protocol::Command& c) {
  std::vector<protocol::SessionId> targets;
  for (const auto& [s, name] : drones_) {
    if (c.drone_id.empty() || name == c.drone_id) targets.push_back(s);
  }
  if (targets.size() != 1) {
    return protocol::CommandAck{c.command_id, c.kind, false,
                                targets.empty() ? (c.drone_id.empty() ? std::string("no drone is connected")
                                                                      : "no drone '" + c.drone_id + "' is connected")
                                                : "several drones are connected: name one with --drone"};
  }
  const uint32_t id = next_id_;
  next_id_ = (next_id_ + 1) & 0x7fffffffu;  // the console's own ids have the top bit
  pending_[id] = Pending{targets.front(), console, c.command_id, c.kind};
  protocol::Command out = c;
  out.command_id = id;
  return Send{targets.front(), out};
}

std::optional<DroneSessions::Forward> DroneSessions::acknowledged(protocol::SessionId from, const protocol::CommandAck& ack) {
  const auto it = pending_.find(ack.command_id);
  if (it == pending_.end() || it->second.drone != from) {
    ++stray_acks_;
    return std::nullopt;
  }
  Forward f{it->second.console, ack};
  f.ack.command_id = it->second.console_id;
  pending_.erase(it);
  return f;
}

}  // namespace alight::ground_station
