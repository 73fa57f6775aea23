#pragma once

#include <functional>
#include <string>

#include "common/clock.hpp"
#include "protocol/log/flight_log.hpp"
#include "protocol/vrpn/mocap_types.hpp"

// What each binary's --record DIR does: one log file a process run, named for the program and
// the start time, with the header filled in and a record method per source. Every method may be
// called from any thread.
namespace alight::protocol::log {

class Recorder {
 public:
  // Creates DIR if needed and DIR/<program>-<UTC yyyymmdd-hhmmss>.alog. Empty on success.
  std::string open(const std::string& dir, const std::string& program, const std::string& config_snapshot,
                   const common::Clock& clock, const std::string& clock_name);
  bool is_open() const { return writer_.is_open(); }

  void message(uint32_t session, bool sent, const Message& m);
  void mocap(const std::string& body, const vrpn::BodyPose& p);
  // The mocap client's pose callback for the two bodies every program tracks, body 0 the drone
  // and body 1 the target: records them while the log is open.
  std::function<void(const vrpn::BodyPose&)> pose_handler();
  void event(const std::string& text);
  void flush() { writer_.flush(); }
  void close() { writer_.close(); }
  const Writer& writer() const { return writer_; }

 private:
  const common::Clock* clock_ = nullptr;
  Writer writer_;
};

// The configuration as a process loaded it, for the log's header: the files by name with their
// text, and the command line's overrides. Files that cannot be read are named with a note.
std::string config_snapshot(const std::vector<std::pair<std::string, std::string>>& named_files,
                            const std::vector<std::string>& overrides);

}  // namespace alight::protocol::log
