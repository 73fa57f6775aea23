#pragma once

#include "common/params.hpp"
#include "drone_app/flight_core.hpp"
#include "drone_app/mission/mission.hpp"

namespace alight::drone_app {

// The "mission" section of drone_app's configuration: the mission's thresholds and the
// setpoints the flight core flies, declared once and validated at load.
struct MissionConfig {
  mission::Params mission;
  FlightParams flight;
};

struct MissionParamsFlat {
  double hover_altitude_m, altitude_tolerance_m, align_error_m, align_hold_s, touchdown_height_m, touchdown_hold_s;
  double target_lost_hold_s, search_climb_s, link_lost_land_after_s, abort_hold_s, track_min_s;
  int search_max_tries;
  double climb_rate_mps, descent_rate_mps, land_in_place_rate_mps, search_climb_m, mocap_timeout_s, target_timeout_s;
  double filter_sigma_ok_m, filter_agree_m, trust_sigma_m, descent_pause_error_m,
      descent_pause_view_deg;
  double ground_height_m;
  double sonar_timeout_s, mocap_lost_descent_mps, position_ki, position_integral_max_mps2,
      position_integral_zone_m;
  bool follow_target_heading, compensate_latency;
  bool calibration_flight;
  double calibration_low_m, calibration_high_m, calibration_leg_s, calibration_yaw_deg,
      calibration_side_m;
  bool land_on_contact;
  double contact_timeout_s;
};

const common::ParamTable<MissionParamsFlat>& mission_param_table();
MissionConfig to_config(const MissionParamsFlat& f);

}  // namespace alight::drone_app
