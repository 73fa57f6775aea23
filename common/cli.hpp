#pragma once

#include <CLI/CLI.hpp>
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

}  // namespace alight::common
