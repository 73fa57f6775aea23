#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "protocol/link/link_server.hpp"
#include "protocol/messages.hpp"

namespace alight::ground_station {

// Who is connected to the station, and where operators' commands and the drones' answers go,
// as pure steps (no sockets): the server tells it of sessions that are ready (past Hello and,
// signed, the key's proof on their own connection) and of sessions lost.
//
//  - One session per drone id: a drone that connects again replaces its older session, which
//    the caller closes; it never counts twice.
//  - A console's command goes to the one drone it names (or the only one), under a command id
//    of the station's own, drawn from a random start each run, so that an answer cannot be
//    guessed; the console gets the answer under its own id.
//  - An answer is taken only from the session the command went to, and only for a command
//    still pending there; anything else is dropped and counted. A lost drone takes its
//    pending commands with it.
class DroneSessions {
 public:
  explicit DroneSessions(uint32_t first_command_id) : next_id_(first_command_id & 0x7fffffffu) {}

  // A drone session is ready; the older session of the same drone id, if any, to close.
  std::optional<protocol::SessionId> drone_ready(protocol::SessionId session, const std::string& drone_id);
  void console_ready(protocol::SessionId session) { consoles_.insert(session); }
  // The commands that were pending on a lost drone, for their consoles to be told.
  struct Forward {
    protocol::SessionId to = 0;
    protocol::CommandAck ack;
  };
  std::vector<Forward> lost(protocol::SessionId session);

  bool is_drone(protocol::SessionId s) const { return drones_.count(s) != 0; }
  bool is_console(protocol::SessionId s) const { return consoles_.count(s) != 0; }
  const std::map<protocol::SessionId, std::string>& drones() const { return drones_; }
  std::string name(protocol::SessionId s) const;

  // A console's command: where it goes, as what; or the refusal to send it back.
  struct Send {
    protocol::SessionId to = 0;
    protocol::Command command;
  };
  std::variant<Send, protocol::CommandAck> route(protocol::SessionId console, const protocol::Command& c);
  // A drone's answer: to which console, under its id; nullopt when it answers nothing this
  // station sent that session (counted in stray_acks()).
  std::optional<Forward> acknowledged(protocol::SessionId from, const protocol::CommandAck& ack);
  uint64_t stray_acks() const { return stray_acks_; }
  size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    protocol::SessionId drone = 0, console = 0;
    uint32_t console_id = 0;
    protocol::CommandKind kind = protocol::CommandKind::kAbort;
  };
  std::map<protocol::SessionId, std::string> drones_;
  std::set<protocol::SessionId> consoles_;
  std::map<uint32_t, Pending> pending_;  // by the station's command id
  uint32_t next_id_;
  uint64_t stray_acks_ = 0;
};

}  // namespace alight::ground_station
