#include "common/shipped_files.hpp"

#include <filesystem>

namespace alight::common {

std::string shipped_dir(const std::string& name) {
  namespace fs = std::filesystem;
  static const fs::path installed = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return fs::path();
    const fs::path share = (exe.parent_path() / ALIGHT_INSTALLED_SHARE_DIR).lexically_normal();
    return fs::is_directory(share, ec) ? share : fs::path();
  }();
  return (installed.empty() ? fs::path(ALIGHT_SOURCE_DIR) / name : installed / name).string();
}

std::string config_dir() { return shipped_dir("config"); }

}  // namespace alight::common
