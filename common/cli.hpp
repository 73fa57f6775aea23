#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

// Options every alight program takes, so both binaries spell them alike.
namespace alight::common {

struct CommonOptions {
  std::string config_file;
  std::vector<std::string> overrides;  // "section.key=value"
  std::string log_level = "info";
  std::string log_file;
  std::string key_file;  // the link's pre-shared key; empty: unsigned
  bool insecure = false;  // an unsigned link off loopback is allowed
};

// Adds --config, --set, --log-level, --log-file, --key and --insecure to app; default_config is
// the file read when --config is not given.
void add_common_options(CLI::App& app, CommonOptions& o, const std::string& default_config);

// Every alight program's exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // at run time: a device, a socket, a file
inline constexpr int kExitUsage = 2;      // the command line or the configuration is wrong
inline constexpr int kExitNotLanded = 3;  // drone_app --platform sim: flew, and did not land

// Parses the command line. nullopt: go on; else the exit code: kExitOk after --help or
// --version (printed), kExitUsage after a usage error (the message and a pointer to --help on
// stderr), where CLI11 itself would exit 105, 106 or 109.
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

}  // namespace alight::common
