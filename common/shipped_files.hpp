#pragma once

#include <string>

namespace alight::common {

// Where the files shipped beside the binaries are (`config`, `tools`): for an installed
// binary, the package's share/alight/NAME, found from the executable's own path so that a
// package unpacked under any prefix finds its files; else the source tree's NAME, for
// binaries run from a build.
std::string shipped_dir(const std::string& name);

// shipped_dir("config"): the configuration files, presets and scenarios.
std::string config_dir();

}  // namespace alight::common
