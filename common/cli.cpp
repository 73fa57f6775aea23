#include "common/cli.hpp"

#include "common/camera_config.hpp"

namespace alight::common {

void add_common_options(CLI::App& app, CommonOptions& o, const std::string& default_config) {
  o.config_file = default_config;
  app.add_option(
         "-c,--config", o.config_file,
         "configuration file (YAML; a relative path: from the working directory, else config/)")
      ->capture_default_str()
      ->transform([](const std::string& path) { return config_path(path); });
  app.add_option("--set", o.overrides, "override one configuration value: section.key=value (repeatable)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, critical or off")
      ->capture_default_str();
  app.add_option("--log-file", o.log_file,
                 "also write the log to this file (appended to, after a line marking the start)");
  app.add_option("--key", o.key_file,
                 "sign and verify every link message with this pre-shared key file (ground_station keygen FILE)");
  app.add_flag("--insecure", o.insecure,
               "allow an unsigned link off loopback (without --key, anyone on the network could command the drone)");
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints help and version itself (code 0), and an error with its own pointer to --help.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return std::nullopt;
}

}  // namespace alight::common
