#pragma once

#include <string>

#include "common/params.hpp"

namespace alight::drone_app {

// Identity of this drone on the link.
struct DroneParams {
  std::string id = "ardrone2-01";
  std::string camera_model = "ardrone2_bottom";
};

const common::ParamTable<DroneParams>& drone_param_table();

}  // namespace alight::drone_app
