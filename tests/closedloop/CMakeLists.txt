# Simulated landings with both binaries, in lockstep so that they are
# deterministic; Debian's Python runs them (python3-yaml, listed in toolchain/deps-host.txt).
set(closedloop_cases
  PaperExperiments.test_static_platform_lands
  PaperExperiments.test_moving_platform_lands
  Campaign.test_twenty_seeds_of_the_moving_platform_land_at_least_nineteen_times
  Failsafes.test_ground_station_killed_during_descent_then_hold_and_land_in_place
  Failsafes.test_ground_station_back_within_the_timeout_and_the_landing_resumes
  Failsafes.test_marker_occluded_for_three_seconds_during_descent
  Failsafes.test_sonar_dead_at_40_cm_in_the_landing_in_place_and_it_still_lands
  Failsafes.test_mocap_lost_at_1_25_m_and_the_descent_touches_down_slowly
  Determinism.test_same_seed_same_logs_and_another_seed_differs
  LabLink.test_answers_come_after_the_scenarios_delays_and_some_are_lost
  LabLink.test_paced_with_the_scenarios_delays_answers_come_late_and_some_are_lost
  Recorder.test_replay_of_a_recorded_lockstep_flight_equals_the_live_answers
  RigCalibration.test_a_landing_without_a_turn_is_refused_naming_the_turn_and_the_stations_log_is_refused
  RigCalibration.test_the_calibration_flight_gives_the_rig_as_the_simulator_made_it
  Ports.test_stations_started_together_listen_on_ports_of_their_own
  Ports.test_a_mocap_port_taken_before_the_drone_binds_it_is_flown_again_on_another
  Operator.test_a_kill_from_the_command_line_stops_the_motors_in_the_descent
  Operator.test_keys_in_the_serve_terminal_abort_then_kill_with_the_status_line_showing_the_drone
)
foreach(case ${closedloop_cases})
  add_test(NAME closedloop.${case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/closedloop_test.py
            --bin ${PROJECT_BINARY_DIR}/bin --work ${CMAKE_CURRENT_BINARY_DIR}/work ${case})
  set_tests_properties(closedloop.${case} PROPERTIES TIMEOUT 900 LABELS closedloop)
endforeach()
