#pragma once

#include <string>

#include "common/cli.hpp"

namespace alight::ground_station {

struct CommandOptions {
  std::string kind;    // start, land, abort or kill
  std::string drone;   // its id; empty: the only drone connected
  std::string server;  // HOST[:PORT] of the running ground_station; default: its link config
  double timeout_s = 5.0;
};

// `ground_station command`: one operator command to a drone through a running ground station,
// for scripts. Connects as a console, sends the command (a kill again every 100 ms until it is
// acknowledged), prints the drone's answer. Exit 0: accepted; 1: refused; 3: no answer in time.
int run_command(const common::CommonOptions& opts, const CommandOptions& o);

}  // namespace alight::ground_station
