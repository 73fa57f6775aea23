#pragma once

#include <string>

// `ground_station log export FILE --mcap OUT`: a flight recorder file as MCAP with Foxglove's
// schemas, to open in Foxglove or any MCAP reader. Every message is on the log's time (the
// instant the process recorded it), placed in the day by the log header's clocks:
//   /camera                foxglove.CompressedImage (the JPEG as sent) or foxglove.RawImage
//   /mocap/<body>          foxglove.PoseInFrame, one topic per rigid body, frame "world"
//   /target/measured       foxglove.PoseInFrame of the marker in this frame, when detected
//   /target/filtered       and the filter's state, and its N-step prediction, when valid
//   /target/predicted
//   /target_state          alight.TargetState (JSON): the station's whole answer
//   /telemetry             alight.Telemetry (JSON)
//   /commands, /command_acks  alight.Command, alight.CommandAck (JSON)
//   /events                foxglove.Log: the mission's transitions and the processes' events
// The world frame is the mocap's as the binaries use it: x forward, y right, z down.
namespace alight::ground_station {

struct LogMcapOptions {
  std::string file;
  std::string out;
  bool force = false;  // replace out if it exists
};

// 0 when written, 1 when the log cannot be read or the file written, 2 when out exists.
int run_log_export_mcap(const LogMcapOptions& o);

}  // namespace alight::ground_station
