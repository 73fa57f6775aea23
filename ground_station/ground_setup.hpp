#pragma once

#include <string>
#include <vector>

#include "common/camera_config.hpp"
#include "common/camera_model.hpp"
#include "common/config.hpp"
#include "common/marker_layout.hpp"
#include "ground_station/estimation/target_filter.hpp"
#include "protocol/link/link_params.hpp"
#include "protocol/mavlink/mavlink_params.hpp"
#include "protocol/vrpn/mocap_params.hpp"

namespace alight::ground_station {

// Everything the ground pipeline is configured with, loaded and validated once, whether the
// server runs live or a log is replayed (so both build the same FrameHandler).
struct GroundSetup {
  protocol::ServerParams link;
  protocol::vrpn::MocapConfig mocap;
  protocol::mavlink::MavlinkConfig mavlink;
  common::CameraConfig camera_cfg;
  common::CameraModel camera;
  common::MarkerLayout layout;
  common::CameraExtrinsics extrinsics;
  estimation::FilterParams filter;
  std::string kf_file;
  std::string snapshot;  // what the flight recorder writes in its header
};

// The main configuration and the filter preset, with the command line's overrides ("kf.*" to
// the preset, the rest to the main file). Throws ConfigError.
GroundSetup load_ground_setup(common::Config main_cfg, common::Config kf_cfg, const std::string& kf_file,
                              const std::vector<std::string>& overrides);
GroundSetup load_ground_setup(const std::string& config_file, const std::string& kf_file,
                              const std::vector<std::string>& overrides);

// From a log's header: the files' texts as recorded and the overrides of that run, with
// `more_overrides` after them. Throws ConfigError when the snapshot lacks them.
GroundSetup setup_from_snapshot(const std::string& snapshot, const std::string& kf_file_override,
                                const std::vector<std::string>& more_overrides);

}  // namespace alight::ground_station
