#pragma once

#include <string>
#include <vector>

// `ground_station calibrate-rig`: the rig calibration (ground_station/rig) on recorded flights.
namespace alight::ground_station {

struct CalibrateRigOptions {
  std::vector<std::string> files;  // drone_app logs
  std::string config_file;  // the station's: the camera, the marker and the mount as configured
  std::vector<std::string> overrides;
  std::string intrinsics_out;  // non-empty: estimate the intrinsics too, and write them here
  bool force = false;          // replace intrinsics_out if it exists
};

int run_calibrate_rig(const CalibrateRigOptions& o);

}  // namespace alight::ground_station
