#include "drone_app/runner_params.hpp"

namespace alight::drone_app {

const common::ParamTable<RunnerParams>& runner_param_table() {
  static const auto table = [] {
    using R = RunnerParams;
    const R d;
    common::ParamTable<R> t("runner");
    t.add("realtime_priority", &R::realtime_priority, 50, "",
          "SCHED_FIFO priority of the control thread, 0 for normal scheduling", {0, 99})
        .add("lock_memory", &R::lock_memory, true, "",
             "mlockall, so no page fault stalls a control cycle")
        .add("jpeg", &R::jpeg, d.jpeg, "", "send camera frames as JPEG (else GRAY8)")
        .add("jpeg_quality", &R::jpeg_quality, d.jpeg_quality, "", "JPEG quality", {10, 100})
        .add("battery_low_v", &R::battery_low_v, d.battery_low_v, "V",
             "battery under this: land in place", {0.0, 30.0})
        .add("moving_platform", &R::moving_platform, d.moving_platform, "",
             "the target moves: track it on mocap while the filter converges")
        .add("telemetry_period_s", &R::telemetry_period_s, d.telemetry_period_s, "s",
             "telemetry to the ground station", {0.05, 60.0})
        .add("pose_at_stamp", &R::pose_at_stamp, d.pose_at_stamp, "",
             "send each image with the mocap pose of the instant it shows (stamp_offset_s before "
             "its stamp), not the newest")
        .add("stamp_offset_s", &R::stamp_offset_s, d.stamp_offset_s, "s",
             "how late an image's stamp is for the instant it shows, against the poses' arrival "
             "(ground_station calibrate-rig prints it)",
             {-0.2, 0.2})
        .add("target_marker_offset_m", &R::target_marker_offset_m, d.target_marker_offset_m, "m",
             "the marker's centre in the platform's mocap body, [x, y] "
             "(ground_station calibrate-rig prints it)",
             {-1.0, 1.0})
        .add("target_marker_yaw_deg", &R::target_marker_yaw_deg, d.target_marker_yaw_deg, "deg",
             "the marker's x axis turned about the platform body's z", {-180.0, 180.0});
    t.require(
        "target_marker_offset_m", [](const R& r) { return r.target_marker_offset_m.size() == 2; },
        "[x, y] in metres");
    return t;
  }();
  return table;
}

}  // namespace alight::drone_app
