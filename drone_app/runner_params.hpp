#pragma once

#include "common/params.hpp"
#include "drone_app/flight_runner.hpp"

namespace alight::drone_app {

// Section `runner`: how FlightRunner drives a real platform (the loop's rate is control's).
const common::ParamTable<RunnerParams>& runner_param_table();

}  // namespace alight::drone_app
