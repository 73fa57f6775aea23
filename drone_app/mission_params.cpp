#include "drone_app/mission_params.hpp"

#include "common/quaternion.hpp"

namespace alight::drone_app {

const common::ParamTable<MissionParamsFlat>& mission_param_table() {
  static const auto table = [] {
    using F = MissionParamsFlat;
    const mission::Params m;
    const FlightParams f;
    common::ParamTable<F> t("mission");
    t.add("hover_altitude_m", &F::hover_altitude_m, m.hover_altitude_m, "m",
          "hover altitude above the floor", {0.3, 10.0})
        .add("altitude_tolerance_m", &F::altitude_tolerance_m, m.altitude_tolerance_m, "m",
             "take-off is done this close", {0.01, 1.0})
        .add("align_error_m", &F::align_error_m, m.align_error_m, "m",
             "horizontal error under which the drone is aligned", {0.01, 1.0})
        .add("align_hold_s", &F::align_hold_s, m.align_hold_s, "s",
             "aligned this long before the descent", {0.0, 30.0})
        .add("touchdown_height_m", &F::touchdown_height_m, m.touchdown_height_m, "m",
             "height over the platform where the motors stop", {0.02, 1.0})
        .add("touchdown_hold_s", &F::touchdown_hold_s, m.touchdown_hold_s, "s",
             "time at touchdown height", {0.0, 10.0})
        .add("target_lost_hold_s", &F::target_lost_hold_s, m.target_lost_hold_s, "s",
             "hold before a search climb", {0.0, 30.0})
        .add("search_climb_s", &F::search_climb_s, m.search_climb_s, "s",
             "length of one search climb", {0.1, 60.0})
        .add("search_max_tries", &F::search_max_tries, m.search_max_tries, "",
             "search climbs before landing in place", {0, 10})
        .add("link_lost_land_after_s", &F::link_lost_land_after_s, m.link_lost_land_after_s, "s",
             "ground station away this long: land in place", {0.5, 120.0})
        .add("abort_hold_s", &F::abort_hold_s, m.abort_hold_s, "s", "hold after an abort",
             {0.0, 60.0})
        .add("track_min_s", &F::track_min_s, m.track_min_s, "s",
             "moving platform: least time tracking on mocap", {0.0, 120.0})
        .add("climb_rate_mps", &F::climb_rate_mps, f.climb_rate_mps, "m/s",
             "take-off and search climb rate", {0.05, 3.0})
        .add("descent_rate_mps", &F::descent_rate_mps, f.descent_rate_mps, "m/s",
             "descent rate over the target", {0.02, 2.0})
        .add("land_in_place_rate_mps", &F::land_in_place_rate_mps, f.land_in_place_rate_mps, "m/s",
             "descent rate of a landing in place", {0.05, 2.0})
        .add("search_climb_m", &F::search_climb_m, f.search_climb_m, "m", "height a search climbs",
             {0.0, 5.0})
        .add("mocap_timeout_s", &F::mocap_timeout_s, f.mocap_timeout_s, "s",
             "older mocap poses are stale", {0.01, 5.0})
        .add("target_timeout_s", &F::target_timeout_s, f.target_timeout_s, "s",
             "older detections are not fresh", {0.01, 5.0})
        .add("filter_sigma_ok_m", &F::filter_sigma_ok_m, f.filter_sigma_ok_m, "m",
             "the filter is converged under this position sigma", {0.001, 5.0})
        .add("filter_agree_m", &F::filter_agree_m, f.filter_agree_m, "m",
             "with the platform on mocap: the prediction must also be this close to it",
             {0.001, 5.0})
        .add("trust_sigma_m", &F::trust_sigma_m, f.trust_sigma_m, "m",
             "a prediction with a larger position sigma is not flown to", {0.01, 10.0})
        .add("descent_pause_error_m", &F::descent_pause_error_m, f.descent_pause_error_m, "m",
             "the descent waits while the horizontal error to the prediction is larger",
             {0.01, 5.0})
        .add("descent_pause_view_deg", &F::descent_pause_view_deg, f.descent_pause_view_deg, "deg",
             "0: off; else the descent waits while the marker is this far off the camera's axis, "
             "and slows from half of it (20 for the AR.Drone 2's camera)",
             {0.0, 90.0})
        .add("ground_height_m", &F::ground_height_m, f.ground_height_m, "m",
             "sonar under this: on the ground", {0.0, 0.5})
        .add("sonar_timeout_s", &F::sonar_timeout_s, f.sonar_timeout_s, "s",
             "an older sonar echo is no echo", {0.02, 5.0})
        .add("mocap_lost_descent_mps", &F::mocap_lost_descent_mps, f.mocap_lost_descent_mps, "m/s",
             "vertical speed of the level descent after mocap loss (accelerometer and sonar)",
             {0.1, 1.0})
        .add("position_ki", &F::position_ki, f.position_ki, "(m/s^2)/(m s)",
             "integral action on the horizontal position error (0: off, the paper's law)",
             {0.0, 10.0})
        .add("position_integral_max_mps2", &F::position_integral_max_mps2,
             f.position_integral_max_mps2, "m/s^2", "the integral's largest share of the command",
             {0.0, 5.0})
        .add("position_integral_zone_m", &F::position_integral_zone_m, f.position_integral_zone_m,
             "m", "the integral grows only while the horizontal error is smaller", {0.01, 2.0})
        .add("follow_target_heading", &F::follow_target_heading, f.follow_target_heading, "",
             "turn with the target's heading while landing")
        .add("compensate_latency", &F::compensate_latency, f.compensate_latency, "",
             "move the prediction on by its age with its own velocity")
        .add("calibration_flight", &F::calibration_flight, m.calibration_flight, "",
             "before landing, fly the calibration pattern over the static marker (for "
             "ground_station calibrate-rig)")
        .add("calibration_low_m", &F::calibration_low_m, m.calibration.low_m, "m",
             "the pattern's first height over the marker", {0.3, 5.0})
        .add("calibration_high_m", &F::calibration_high_m, m.calibration.high_m, "m",
             "its last height (the middle one between)", {0.3, 5.0})
        .add("calibration_leg_s", &F::calibration_leg_s, m.calibration.leg_s, "s",
             "time at each of its three heights", {2.0, 120.0})
        .add("calibration_yaw_deg", &F::calibration_yaw_deg,
             m.calibration.yaw_rad / common::kRadPerDeg, "deg", "its yaw sweep's amplitude",
             {0.0, 90.0})
        .add("calibration_side_m", &F::calibration_side_m, m.calibration.side_m, "m",
             "its sideways moves' amplitude on each axis", {0.0, 1.0})
        .add("land_on_contact", &F::land_on_contact, m.land_on_contact, "",
             "from the touchdown height, descend onto the plate and stop the motors on contact "
             "(low thrust with the accelerometer at g, then pressing down at 0.7 of hover "
             "thrust without moving), instead of at that height")
        .add("contact_timeout_s", &F::contact_timeout_s, m.contact_timeout_s, "s",
             "landing on contact: stop the motors after this long in Touchdown all the same",
             {0.5, 30.0});
    t.require("touchdown_height_m", [](const F& f) { return f.touchdown_height_m < f.hover_altitude_m; },
              "less than hover_altitude_m");
    return t;
  }();
  return table;
}

MissionConfig to_config(const MissionParamsFlat& f) {
  MissionConfig c;
  c.mission = {f.hover_altitude_m,
               f.altitude_tolerance_m,
               f.align_error_m,
               f.align_hold_s,
               f.touchdown_height_m,
               f.touchdown_hold_s,
               f.target_lost_hold_s,
               f.search_climb_s,
               f.search_max_tries,
               f.link_lost_land_after_s,
               f.abort_hold_s,
               f.track_min_s,
               f.calibration_flight,
               {f.calibration_low_m, f.calibration_high_m, f.calibration_leg_s,
                f.calibration_yaw_deg * common::kRadPerDeg, f.calibration_side_m},
               f.land_on_contact,
               f.contact_timeout_s};
  c.flight.climb_rate_mps = f.climb_rate_mps;
  c.flight.descent_rate_mps = f.descent_rate_mps;
  c.flight.land_in_place_rate_mps = f.land_in_place_rate_mps;
  c.flight.search_climb_m = f.search_climb_m;
  c.flight.mocap_timeout_s = f.mocap_timeout_s;
  c.flight.target_timeout_s = f.target_timeout_s;
  c.flight.filter_sigma_ok_m = f.filter_sigma_ok_m;
  c.flight.filter_agree_m = f.filter_agree_m;
  c.flight.trust_sigma_m = f.trust_sigma_m;
  c.flight.descent_pause_error_m = f.descent_pause_error_m;
  c.flight.descent_pause_view_deg = f.descent_pause_view_deg;
  c.flight.follow_target_heading = f.follow_target_heading;
  c.flight.compensate_latency = f.compensate_latency;
  c.flight.ground_height_m = f.ground_height_m;
  c.flight.sonar_timeout_s = f.sonar_timeout_s;
  c.flight.mocap_lost_descent_mps = f.mocap_lost_descent_mps;
  c.flight.position_ki = f.position_ki;
  c.flight.position_integral_max_mps2 = f.position_integral_max_mps2;
  c.flight.position_integral_zone_m = f.position_integral_zone_m;
  return c;
}

}  // namespace alight::drone_app
