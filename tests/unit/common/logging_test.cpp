#include "common/logging.hpp"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/params.hpp"

namespace alight::common {
namespace {

std::string read_all(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A process restarted with the same --log-file keeps the log of the run before it, and each
// start is marked.
TEST(Logging, ALogFileIsAppendedToWithAStartLine) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("alight_logging_test_" + std::to_string(::getpid()) + ".log");
  std::filesystem::remove(file);
  setup_logging("drone", "info", file.string());
  spdlog::info("first run's last words");
  spdlog::default_logger()->flush();
  setup_logging("drone", "info", file.string());
  spdlog::info("second run");
  spdlog::default_logger()->flush();
  const std::string text = read_all(file);
  EXPECT_EQ(count(text, "first run's last words"), 1u) << text;
  EXPECT_EQ(count(text, "second run"), 1u) << text;
  EXPECT_EQ(count(text, "---- drone started, pid "), 2u) << text;
  EXPECT_LT(text.find("first run's last words"), text.find("second run"));
  setup_logging("test", "info");
  std::filesystem::remove(file);
}

TEST(Logging, AnUnknownLevelIsAConfigError) {
  EXPECT_THROW(setup_logging("drone", "loud"), ConfigError);
}

}  // namespace
}  // namespace alight::common
