#pragma once

#include <string>

namespace alight::common {

// Sets up spdlog's default logger for a process: coloured console, plus a file when `file` is
// not empty (appended to, after a line that marks the start). `level` is one of trace, debug, info,
// warn, error, critical, off; throws ConfigError on any other.
void setup_logging(const std::string& process_name, const std::string& level, const std::string& file = "");

}  // namespace alight::common
