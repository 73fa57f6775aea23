#include "ground_station/operator_console.hpp"

#include "common/printable.hpp"

#include <fmt/format.h>

#include <cctype>

namespace alight::ground_station {

using protocol::CommandKind;

const char* command_word(CommandKind kind) {
  switch (kind) {
    case CommandKind::kStartMission: return "start";
    case CommandKind::kLand: return "land";
    case CommandKind::kAbort: return "abort";
    case CommandKind::kKill: return "kill";
  }
  return "?";
}

std::optional<CommandKind> parse_command_word(const std::string& word) {
  for (const auto k : {CommandKind::kStartMission, CommandKind::kLand, CommandKind::kAbort, CommandKind::kKill}) {
    if (word == command_word(k)) return k;
  }
  return std::nullopt;
}

void OperatorConsole::drone_connected(protocol::SessionId session, const std::string& id) {
  drones_[session] = Drone{id, std::nullopt, 0, {}};
  if (!selected_) selected_ = session;
  feedback_ = "drone " + id + " connected";
}

void OperatorConsole::drone_lost(protocol::SessionId session, const std::string& reason) {
  const auto it = drones_.find(session);
  if (it == drones_.end()) return;
  feedback_ = "drone " + common::printable(it->second.id) + " lost: " + common::printable(reason);
  for (auto p = pending_.begin(); p != pending_.end();) {
    if (p->second.send.session != session) {
      ++p;
      continue;
    }
    feedback_ += std::string("; its ") + command_word(p->second.send.command.kind) + " was never acknowledged";
    p = pending_.erase(p);
  }
  drones_.erase(it);
  if (kill_target_ == session) kill_armed_ns_ = -1;
  if (selected_ == session) {
    selected_.reset();
    if (!drones_.empty()) selected_ = drones_.begin()->first;
  }
}

void OperatorConsole::telemetry(protocol::SessionId session, const protocol::Telemetry& t, int64_t now_ns) {
  const auto it = drones_.find(session);
  if (it == drones_.end()) return;
  it->second.telemetry = t;
  it->second.telemetry_ns = now_ns;
}

void OperatorConsole::link(protocol::SessionId session, const LinkFigures& f) {
  if (const auto it = drones_.find(session); it != drones_.end()) it->second.link = f;
}

bool OperatorConsole::acknowledged(protocol::SessionId from, const protocol::CommandAck& ack, int64_t now_ns) {
  if (!ours(ack.command_id)) return false;
  const auto it = pending_.find(ack.command_id);
  if (it == pending_.end()) return true;  // a second answer to a resent kill
  const auto& p = it->second;
  if (p.send.session != from) {
    ++stray_acks_;  // another peer answering for the drone: it stops no resend
    return true;
  }
  feedback_ = fmt::format("{}: {} {}: {} ({:.0f} ms{})", name(p.send.session), command_word(ack.kind),
                          ack.accepted ? "accepted" : "REFUSED", common::printable(ack.reason), (now_ns - p.first_ns) / 1e6,
                          p.sends > 1 ? fmt::format(", sent {} times", p.sends) : std::string());
  pending_.erase(it);
  return true;
}

std::optional<OperatorConsole::Send> OperatorConsole::command(CommandKind kind, int64_t now_ns) {
  const auto target = kind == CommandKind::kKill ? kill_target_ : selected_;
  if (!target || !drones_.count(*target)) {
    feedback_ = std::string("no drone connected: ") + command_word(kind) + " not sent";
    return std::nullopt;
  }
  Send s;
  s.session = *target;
  s.command.command_id = 0x80000000u | next_id_++;
  s.command.kind = kind;
  s.command.drone_id = drones_.at(*target).id;
  pending_[s.command.command_id] = Pending{s, now_ns, now_ns, 1};
  feedback_ = fmt::format("{}: {} sent", name(*target), command_word(kind));
  return s;
}

OperatorConsole::KeyResult OperatorConsole::key(char c, int64_t now_ns) {
  KeyResult r;
  const char k = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (k != 'k') kill_armed_ns_ = -1;
  if (k != 'q') quit_armed_ns_ = -1;
  switch (k) {
    case 's': r.send = command(CommandKind::kStartMission, now_ns); break;
    case 'l': r.send = command(CommandKind::kLand, now_ns); break;
    case 'a': r.send = command(CommandKind::kAbort, now_ns); break;
    case 'k':
      if (kill_armed_ns_ >= 0 && now_ns - kill_armed_ns_ <= p_.kill_confirm_ns) {
        kill_armed_ns_ = -1;
        r.send = command(CommandKind::kKill, now_ns);
      } else if (!selected_) {
        feedback_ = "no drone connected: kill not sent";
      } else {
        kill_armed_ns_ = now_ns;
        kill_target_ = selected_;
        feedback_ = "KILL " + name(*selected_) + "'s motors? press k again within 1 s";
      }
      break;
    case '\t':
    case 'n':
      if (drones_.empty()) {
        feedback_ = "no drone connected";
      } else {
        auto it = selected_ ? drones_.upper_bound(*selected_) : drones_.begin();
        if (it == drones_.end()) it = drones_.begin();
        selected_ = it->first;
        feedback_ = "keys act on " + name(*selected_);
      }
      break;
    case 'q':
      if (drones_.empty() || (quit_armed_ns_ >= 0 && now_ns - quit_armed_ns_ <= p_.quit_confirm_ns)) {
        r.quit = true;
        feedback_ = "quitting";
      } else {
        quit_armed_ns_ = now_ns;
        feedback_ = "quit? connected drones lose their link and land by their failsafe: press q again";
      }
      break;
    default:
      if (k >= '1' && k <= '9') {
        const size_t place = static_cast<size_t>(k - '1');
        if (place >= drones_.size()) {
          feedback_ = fmt::format("no drone {} ({} connected)", place + 1, drones_.size());
        } else {
          selected_ = std::next(drones_.begin(), static_cast<long>(place))->first;
          feedback_ = "keys act on " + name(*selected_);
        }
      } else if (k != '\r' && k != '\n' && k != ' ') {
        feedback_ = fmt::format("key '{}' does nothing", std::isprint(static_cast<unsigned char>(c)) ? std::string(1, c) : "?");
      }
  }
  return r;
}

std::vector<OperatorConsole::Send> OperatorConsole::tick(int64_t now_ns) {
  std::vector<Send> due;
  for (auto it = pending_.begin(); it != pending_.end();) {
    auto& p = it->second;
    if (p.send.command.kind == CommandKind::kKill) {
      if (now_ns - p.last_ns >= p_.resend_ns) {
        p.last_ns = now_ns;
        ++p.sends;
        due.push_back(p.send);
      }
    } else if (now_ns - p.first_ns >= p_.answer_timeout_ns) {
      feedback_ = fmt::format("{}: no answer to {} in {:.0f} s", name(p.send.session), command_word(p.send.command.kind),
                              p_.answer_timeout_ns / 1e9);
      it = pending_.erase(it);
      continue;
    }
    ++it;
  }
  return due;
}

std::string OperatorConsole::name(protocol::SessionId session) const {
  const auto it = drones_.find(session);
  return it == drones_.end() ? "drone ?" : "drone " + common::printable(it->second.id);
}

std::vector<std::string> OperatorConsole::drone_lines(int64_t now_ns) const {
  std::vector<std::string> lines;
  for (const auto& [session, d] : drones_) {
    std::string line = (selected_ == session && drones_.size() > 1 ? "> " : "") + common::printable(d.id) + "  ";
    if (!d.telemetry) {
      line += "no telemetry yet";
    } else {
      const auto& t = *d.telemetry;
      line += fmt::format("{} ({})", common::printable(t.phase_name), common::printable(t.last_transition));
      if (t.battery_v > 0) {
        line += fmt::format(" | battery {:.2f} V {:.0f}%{}", t.battery_v, 100.0 * t.battery_fraction,
                            t.battery_fraction < 0.2f ? " LOW" : "");
      } else {
        line += " | battery unknown";
      }
      line += fmt::format(" | loop {:.0f} Hz p99 {:.0f} us, {} overruns", t.loop_rate_hz, t.loop_jitter_p99_us, t.loop_overruns);
      const double age_s = (now_ns - d.telemetry_ns) / 1e9;
      if (now_ns - d.telemetry_ns > p_.telemetry_stale_ns) line += fmt::format(" | TELEMETRY {:.0f} s OLD", age_s);
    }
    line += fmt::format(" | link {:.0f} fps, rtt {:.1f} ms, {}", d.link.frames_per_s, d.link.rtt_ms,
                        d.link.signed_link ? "signed" : "UNSIGNED");
    if (d.link.rejected > 0) line += fmt::format(", {} rejected", d.link.rejected);
    lines.push_back(std::move(line));
  }
  return lines;
}

std::string OperatorConsole::legend() const {
  std::string s = "keys: s start  l land  a abort  k k KILL  ";
  if (drones_.size() > 1) s += "tab/1-9 drone  ";
  s += "q quit";
  if (selected_) s += " | on " + name(*selected_);
  if (!feedback_.empty()) s += " | " + feedback_;
  return s;
}

}  // namespace alight::ground_station
