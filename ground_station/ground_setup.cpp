#include "ground_station/ground_setup.hpp"

#include <yaml-cpp/yaml.h>

#include "protocol/log/recorder.hpp"

namespace alight::ground_station {

GroundSetup load_ground_setup(common::Config cfg, common::Config kf_cfg, const std::string& kf_file,
                              const std::vector<std::string>& overrides) {
  std::vector<std::string> main_overrides, kf_overrides;
  for (const auto& o : overrides) (o.rfind("kf.", 0) == 0 ? kf_overrides : main_overrides).push_back(o);
  cfg.add_overrides(main_overrides);
  kf_cfg.add_overrides(kf_overrides);
  GroundSetup s;
  s.link = cfg.get(protocol::server_param_table());
  s.mocap = cfg.get(protocol::vrpn::mocap_param_table());
  s.camera_cfg = cfg.get(common::camera_param_table());
  s.mavlink = cfg.get(protocol::mavlink::mavlink_param_table());
  cfg.check_all_used();
  s.filter = kf_cfg.get(estimation::filter_param_table());
  kf_cfg.check_all_used();
  s.camera = common::load_camera_model(common::config_path(s.camera_cfg.calibration));
  s.layout = common::load_marker_layout(common::config_path(s.camera_cfg.layout));
  s.extrinsics = common::extrinsics(s.camera_cfg);
  s.kf_file = kf_file;
  return s;
}

GroundSetup load_ground_setup(const std::string& config_file, const std::string& kf_file,
                              const std::vector<std::string>& overrides) {
  auto s = load_ground_setup(common::Config::from_file(config_file), common::Config::from_file(common::config_path(kf_file)),
                             kf_file, overrides);
  s.snapshot = protocol::log::config_snapshot({{"config", config_file},
                                               {"kf", common::config_path(kf_file)},
                                               {"calibration", common::config_path(s.camera_cfg.calibration)},
                                               {"layout", common::config_path(s.camera_cfg.layout)}},
                                              overrides);
  return s;
}

GroundSetup setup_from_snapshot(const std::string& snapshot, const std::string& kf_file_override,
                                const std::vector<std::string>& more_overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(snapshot);
  } catch (const YAML::Exception& e) {
    throw common::ConfigError("the log's header", "", std::string("its configuration is not YAML: ") + e.what());
  }
  const auto text_of = [&](const char* role) -> YAML::Node {
    const auto n = root["files"][role];
    if (!n || !n["text"]) throw common::ConfigError("the log's header", "", std::string("no recorded ") + role + " file");
    return n;
  };
  std::vector<std::string> overrides;
  for (const auto& o : root["overrides"]) overrides.push_back(o.as<std::string>());
  overrides.insert(overrides.end(), more_overrides.begin(), more_overrides.end());
  const auto main_node = text_of("config");
  auto main_cfg = common::Config::from_string(main_node["text"].as<std::string>(),
                                              "the log's " + main_node["path"].as<std::string>(""));
  if (!kf_file_override.empty()) {
    return load_ground_setup(std::move(main_cfg), common::Config::from_file(common::config_path(kf_file_override)),
                             kf_file_override, overrides);
  }
  const auto kf_node = text_of("kf");
  const auto kf_path = kf_node["path"].as<std::string>("");
  return load_ground_setup(std::move(main_cfg),
                           common::Config::from_string(kf_node["text"].as<std::string>(), "the log's " + kf_path),
                           kf_path, overrides);
}

}  // namespace alight::ground_station
