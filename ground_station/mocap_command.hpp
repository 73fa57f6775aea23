#pragma once

#include <string>
#include <vector>

#include "common/cli.hpp"

namespace alight::ground_station {

// `ground_station mocap`: prints every pose of the named bodies as it arrives, one line each
// (body, receive time, position, quaternion, update rate), until SIGINT.
struct MocapCommandOptions {
  std::string server;               // overrides mocap.server when not empty
  std::vector<std::string> bodies;  // NAME or NAME@SENSOR
  std::string mode;                 // overrides mocap.mode when not empty
  std::string frame;                // overrides mocap.frame when not empty
};

int run_mocap_command(const common::CommonOptions& common, const MocapCommandOptions& options);

}  // namespace alight::ground_station
