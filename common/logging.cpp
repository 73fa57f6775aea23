#include "common/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <memory>
#include <vector>

#include "common/params.hpp"

namespace alight::common {

void setup_logging(const std::string& process_name, const std::string& level, const std::string& file) {
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    throw ConfigError("command line", "log-level", "expected one of trace, debug, info, warn, error, critical, off; got '" + level + "'");
  }
  constexpr const char* kPattern = "%Y-%m-%d %H:%M:%S.%e [%n] %^%l%$ %v";
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!file.empty()) {
    // Appended to, so that a restart (a drone rebooted in the field) keeps the run before it;
    // each start is marked in the file.
    auto to_file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file, false);
    spdlog::logger start(process_name, to_file);
    start.set_pattern(kPattern);
    start.info("---- {} started, pid {} ----", process_name, static_cast<long>(::getpid()));
    sinks.push_back(to_file);
  }
  auto logger = std::make_shared<spdlog::logger>(process_name, sinks.begin(), sinks.end());
  logger->set_level(lvl);
  logger->set_pattern(kPattern);
  spdlog::set_default_logger(logger);
}

}  // namespace alight::common
