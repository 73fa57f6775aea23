#include "drone_app/drone_params.hpp"

namespace alight::drone_app {

const common::ParamTable<DroneParams>& drone_param_table() {
  static const auto table = [] {
    common::ParamTable<DroneParams> t("drone");
    t.add("id", &DroneParams::id, std::string("ardrone2-01"), "", "this drone's name on the link (at most 64 bytes)")
        .add("camera_model", &DroneParams::camera_model, std::string("ardrone2_bottom"), "",
             "id of the camera calibration the ground station should use");
    t.require("id", [](const DroneParams& p) { return !p.id.empty() && p.id.size() <= 64; },
              "a non-empty name of at most 64 bytes");
    return t;
  }();
  return table;
}

}  // namespace alight::drone_app
