#include "drone_app/mission/mission.hpp"

#include <array>

namespace alight::drone_app::mission {

namespace {

using S = State;

bool airborne(S s) {
  switch (s) {
    case S::kTakingOff: case S::kHover: case S::kTrackOnMocap: case S::kAlign: case S::kDescend: case S::kTouchdown:
    case S::kTargetLost: case S::kSearch: case S::kLinkLost: case S::kAbort: case S::kLandInPlace: case S::kBatteryLow:
    case S::kCalibrate:
      return true;
    default:
      return false;
  }
}

bool landing_on_target(S s) { return s == S::kDescend || s == S::kTouchdown; }

struct Row {
  bool (*from)(S);  // the states this row applies in
  bool (*when)(S, const Inputs&, const Params&);
  S to;
  std::string_view reason;
};

template <S... Ss>
bool in(S s) {
  return ((s == Ss) || ...);
}

// The table. Order is priority.
constexpr Row kRows[] = {
    // Operator kill: from anything that may spin.
    {[](S s) { return s != S::kKill && s != S::kIdle && s != S::kLanded; },
     [](S, const Inputs& i, const Params&) { return i.kill; }, S::kKill, "operator kill"},
    {[](S s) { return s != S::kKill && s != S::kIdle && s != S::kLanded; },
     [](S, const Inputs& i, const Params&) { return i.motor_fault; }, S::kKill,
     "motor fault: motors stopped"},
    // Position feedback gone while flying: nothing else can be flown.
    {[](S s) { return airborne(s) && s != S::kMocapLost; },
     [](S, const Inputs& i, const Params&) { return !i.mocap_fresh; }, S::kMocapLost,
     "mocap pose stale: descending level on the sonar"},
    {[](S s) { return airborne(s) && s != S::kMocapLost; },
     [](S, const Inputs& i, const Params&) { return i.numeric_fault; }, S::kMocapLost,
     "non-finite flight command: descending level"},
    {in<S::kMocapLost>, [](S, const Inputs& i, const Params&) { return i.on_ground; }, S::kLanded,
     "on the ground after mocap loss"},
    // The last wall of a landing whose contact is never seen (a dead sonar, say): the time
    // its height needs, twice over and then some.
    {in<S::kMocapLost, S::kLandInPlace>,
     [](S, const Inputs& i, const Params&) { return i.landing_overdue; }, S::kLanded,
     "landing timed out: motors stopped"},
    // Battery: a landing already under way goes on; anything else lands in place.
    {[](S s) {
       return airborne(s) && !landing_on_target(s) && s != S::kBatteryLow && s != S::kLandInPlace;
     },
     [](S, const Inputs& i, const Params&) { return i.battery_low; }, S::kBatteryLow,
     "battery low: landing in place"},
    {in<S::kBatteryLow>, [](S, const Inputs&, const Params&) { return true; }, S::kLandInPlace,
     "landing in place"},
    // Operator abort: hold, then land in place.
    {[](S s) { return airborne(s) && s != S::kAbort && s != S::kLandInPlace; },
     [](S, const Inputs& i, const Params&) { return i.abort; }, S::kAbort, "operator abort"},
    {in<S::kAbort>,
     [](S, const Inputs& i, const Params& p) { return i.time_in_state_s >= p.abort_hold_s; },
     S::kLandInPlace, "abort hold over: landing in place"},
    // Ground station gone: hold on mocap; land in place if it stays away; resume if it comes back.
    // Not from Abort: it already holds and lands in place sooner than a lost link would, and
    // the resume through Hover would undo the operator's abort when the link came back.
    {[](S s) { return airborne(s) && s != S::kLinkLost && s != S::kLandInPlace && s != S::kAbort; },
     [](S, const Inputs& i, const Params&) { return !i.link_up; }, S::kLinkLost,
     "ground station link lost: holding"},
    {in<S::kLinkLost>,
     [](S, const Inputs& i, const Params& p) {
       return !i.link_up && i.link_down_s >= p.link_lost_land_after_s;
     },
     S::kLandInPlace, "link still lost: landing in place"},
    // Back through Hover, whatever it was doing: the flow picks up from there.
    {in<S::kLinkLost>, [](S, const Inputs& i, const Params&) { return i.link_up; }, S::kHover,
     "link back: resuming from hover"},
    {in<S::kLandInPlace>, [](S, const Inputs& i, const Params&) { return i.on_ground; }, S::kLanded,
     "landed in place"},
    // Operator land: from hovering, tracking or calibrating, go and land on the target.
    {in<S::kHover, S::kTrackOnMocap, S::kCalibrate>,
     [](S, const Inputs& i, const Params&) { return i.land; }, S::kAlign, "operator land"},
    // The flight.
    {in<S::kIdle>,
     [](S, const Inputs& i, const Params&) { return i.start && i.ready_to_arm && !i.motor_fault; },
     S::kArmed, "armed"},
    {in<S::kArmed>, [](S, const Inputs&, const Params&) { return true; }, S::kTakingOff,
     "taking off"},
    {in<S::kTakingOff>,
     [](S, const Inputs& i, const Params& p) {
       return i.altitude_m >= p.hover_altitude_m - p.altitude_tolerance_m;
     },
     S::kHover, "at hover altitude"},
    {in<S::kHover>, [](S, const Inputs& i, const Params&) { return i.moving_platform; },
     S::kTrackOnMocap, "moving platform: tracking it on mocap while the filter converges"},
    {in<S::kHover>,
     [](S, const Inputs& i, const Params& p) {
       return p.calibration_flight && !i.moving_platform && i.target_fresh;
     },
     S::kCalibrate, "target in view: flying the calibration pattern"},
    {in<S::kCalibrate>,
     [](S, const Inputs& i, const Params& p) {
       return i.time_in_state_s >= p.calibration.duration_s();
     },
     S::kAlign, "calibration pattern flown: aligning"},
    {in<S::kHover>,
     [](S, const Inputs& i, const Params&) { return !i.moving_platform && i.target_fresh; },
     S::kAlign, "target in view: aligning"},
    {in<S::kTrackOnMocap>,
     [](S, const Inputs& i, const Params& p) {
       return i.time_in_state_s >= p.track_min_s && i.filter_converged && i.target_fresh;
     },
     S::kAlign, "filter converged: aligning on the prediction"},
    // Target lost while following it: hold on the prediction, then climb and search. Not in
    // Touchdown: that close the marker may fill or leave the view, and the last half second
    // flies on the prediction.
    {in<S::kAlign, S::kDescend>, [](S, const Inputs& i, const Params&) { return !i.target_fresh; },
     S::kTargetLost, "target lost: holding on the prediction"},
    {in<S::kTargetLost>, [](S, const Inputs& i, const Params&) { return i.target_fresh; },
     S::kAlign, "target back"},
    {in<S::kTargetLost>,
     [](S, const Inputs& i, const Params& p) {
       return i.time_in_state_s >= p.target_lost_hold_s && i.search_tries < p.search_max_tries;
     },
     S::kSearch, "target still lost: climbing to search"},
    {in<S::kTargetLost>,
     [](S, const Inputs& i, const Params& p) {
       return i.time_in_state_s >= p.target_lost_hold_s && i.search_tries >= p.search_max_tries;
     },
     S::kLandInPlace, "target not found after the searches: landing in place"},
    {in<S::kSearch>, [](S, const Inputs& i, const Params&) { return i.target_fresh; }, S::kAlign,
     "target reacquired"},
    {in<S::kSearch>,
     [](S, const Inputs& i, const Params& p) { return i.time_in_state_s >= p.search_climb_s; },
     S::kTargetLost, "search climb over"},
    {in<S::kAlign>,
     [](S, const Inputs& i, const Params& p) {
       return i.horizontal_error_m < p.align_error_m && i.aligned_for_s >= p.align_hold_s;
     },
     S::kDescend, "aligned: descending"},
    {in<S::kDescend>,
     [](S, const Inputs& i, const Params& p) {
       return i.height_over_target_m <= p.touchdown_height_m;
     },
     S::kTouchdown, "at touchdown height"},
    {in<S::kTouchdown>,
     [](S, const Inputs& i, const Params& p) {
       return !p.land_on_contact && i.time_in_state_s >= p.touchdown_hold_s;
     },
     S::kLanded, "touchdown: motors stopped"},
    {in<S::kTouchdown>,
     [](S, const Inputs& i, const Params& p) { return p.land_on_contact && i.contact; }, S::kLanded,
     "contact with the plate: motors stopped"},
    {in<S::kTouchdown>,
     [](S, const Inputs& i, const Params& p) {
       return p.land_on_contact && i.time_in_state_s >= p.contact_timeout_s;
     },
     S::kLanded, "no contact felt in time: motors stopped"},
};

}  // namespace

std::optional<Transition> next(State s, const Inputs& in, const Params& p) {
  for (const Row& r : kRows) {
    if (r.from(s) && r.when(s, in, p)) return Transition{r.to, r.reason};
  }
  return std::nullopt;
}

bool motors_allowed(State s) { return s != S::kIdle && s != S::kLanded && s != S::kKill; }

std::string_view name(State s) {
  static constexpr std::array<std::string_view, kStateCount> names = {
      "Idle",      "Armed",      "TakingOff", "Hover",       "TrackOnMocap", "Align",
      "Descend",   "Touchdown",  "Landed",    "TargetLost",  "Search",       "LinkLost",
      "MocapLost", "BatteryLow", "Abort",     "LandInPlace", "Kill",         "Calibrate"};
  return names[static_cast<size_t>(s)];
}

}  // namespace alight::drone_app::mission
