#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "protocol/link/link_server.hpp"
#include "protocol/messages.hpp"

namespace alight::ground_station {

// The operator's console in `ground_station serve`'s terminal, as pure steps: key presses in,
// commands out; drones, their telemetry and the link's figures in, status lines out. The
// terminal, the socket and the clock are the caller's.
//
// Keys: s start the mission, l land now, a abort (hold, then land in place), k twice within a
// second kill the motors, tab (or n) the next drone, 1-9 a drone by its place, q quit (twice
// when a drone is connected: it would lose its link). Every key acts on one drone, named in
// the legend; with none connected a key says so and sends nothing.
//
// A kill is sent again every resend period until the drone acknowledges it (or is lost); any
// other command that has no answer within the answer timeout is reported as unanswered.
class OperatorConsole {
 public:
  struct Params {
    int64_t kill_confirm_ns = 1'000'000'000;  // the second k must come within this
    int64_t quit_confirm_ns = 2'000'000'000;
    int64_t resend_ns = 100'000'000;
    int64_t answer_timeout_ns = 3'000'000'000;
    int64_t telemetry_stale_ns = 3'000'000'000;
    uint32_t first_command_id = 1;  // the station draws it at random each run
  };
  // The link as the ground station sees one drone's session.
  struct LinkFigures {
    double frames_per_s = 0;
    double rtt_ms = 0;
    uint64_t rejected = 0;  // dropped unverified (unsigned, bad signature, replayed) or malformed
    bool signed_link = false;
  };
  struct Send {
    protocol::SessionId session = 0;
    protocol::Command command;
  };
  struct KeyResult {
    std::optional<Send> send;
    bool quit = false;
  };

  OperatorConsole() : OperatorConsole(Params{}) {}
  explicit OperatorConsole(Params p) : p_(p), next_id_(p.first_command_id) {}

  void drone_connected(protocol::SessionId session, const std::string& id);
  void drone_lost(protocol::SessionId session, const std::string& reason);
  void telemetry(protocol::SessionId session, const protocol::Telemetry& t, int64_t now_ns);
  void link(protocol::SessionId session, const LinkFigures& f);
  // False when the acknowledgement is not for a command of this console (a `ground_station
  // command` client's, say). One from another session than the command went to is dropped
  // (counted in stray_acks()): it neither stops a kill's resends nor says "accepted".
  bool acknowledged(protocol::SessionId from, const protocol::CommandAck& ack, int64_t now_ns);
  uint64_t stray_acks() const { return stray_acks_; }

  KeyResult key(char c, int64_t now_ns);
  // What is due again now (unacknowledged kills); notes unanswered commands in the feedback.
  std::vector<Send> tick(int64_t now_ns);

  // One line per drone (the one keys act on marked "> "), then the legend with the last
  // feedback. Without a terminal, the caller logs the drone lines instead.
  std::vector<std::string> drone_lines(int64_t now_ns) const;
  std::string legend() const;
  const std::string& feedback() const { return feedback_; }
  std::optional<protocol::SessionId> selected() const { return selected_; }
  // Console command ids have the top bit set; `ground_station command` clients' never do.
  static bool ours(uint32_t command_id) { return (command_id & 0x80000000u) != 0; }

 private:
  struct Drone {
    std::string id;
    std::optional<protocol::Telemetry> telemetry;
    int64_t telemetry_ns = 0;
    LinkFigures link;
  };
  struct Pending {
    Send send;
    int64_t first_ns = 0, last_ns = 0;
    int sends = 1;
  };
  std::optional<Send> command(protocol::CommandKind kind, int64_t now_ns);
  std::string name(protocol::SessionId session) const;

  Params p_;
  std::map<protocol::SessionId, Drone> drones_;
  std::optional<protocol::SessionId> selected_;
  std::map<uint32_t, Pending> pending_;
  uint32_t next_id_;
  uint64_t stray_acks_ = 0;
  int64_t kill_armed_ns_ = -1, quit_armed_ns_ = -1;
  std::optional<protocol::SessionId> kill_target_;
  std::string feedback_;
};

// A command kind as the operator types it: start, land, abort, kill; and back.
const char* command_word(protocol::CommandKind kind);
std::optional<protocol::CommandKind> parse_command_word(const std::string& word);

}  // namespace alight::ground_station
