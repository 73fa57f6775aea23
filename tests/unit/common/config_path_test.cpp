#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/camera_config.hpp"

namespace alight::common {
namespace {

// The working directory of the test, changed for its duration.
class InDirectory {
 public:
  explicit InDirectory(const std::filesystem::path& dir)
      : before_(std::filesystem::current_path()) {
    std::filesystem::create_directories(dir);
    std::filesystem::current_path(dir);
  }
  ~InDirectory() { std::filesystem::current_path(before_); }

 private:
  std::filesystem::path before_;
};

// `tune ... --out kf_mine.yaml` then `--kf kf_mine.yaml`: a relative path is the working
// directory's file when there is one, else config/'s; an absolute one is itself.
TEST(ConfigPath, ARelativePathIsTheWorkingDirectorysFileElseConfigs) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("alight_config_path_" + std::to_string(::getpid()));
  InDirectory here(dir);
  EXPECT_EQ(config_path("kf_paper_moving.yaml"),
            std::string(ALIGHT_CONFIG_DIR) + "/kf_paper_moving.yaml");
  std::ofstream("kf_mine.yaml") << "kf: {}\n";
  EXPECT_EQ(config_path("kf_mine.yaml"), "kf_mine.yaml");
  std::ofstream("kf_paper_moving.yaml") << "kf: {}\n";
  EXPECT_EQ(config_path("kf_paper_moving.yaml"), "kf_paper_moving.yaml");
  // A directory of that name is not a configuration file.
  std::filesystem::create_directories("scenarios/paper_moving.yaml");
  EXPECT_EQ(config_path("scenarios/paper_moving.yaml"),
            std::string(ALIGHT_CONFIG_DIR) + "/scenarios/paper_moving.yaml");
  EXPECT_EQ(config_path("/etc/alight.yaml"), "/etc/alight.yaml");
  std::filesystem::current_path(dir.parent_path());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace alight::common
