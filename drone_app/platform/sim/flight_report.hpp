#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "common/camera_model.hpp"
#include "common/fixed_rate_loop.hpp"
#include "drone_app/mission/mission.hpp"
#include "protocol/messages.hpp"

// What a simulated run measured, against the simulator's truth: the rows of the flight, each
// answer of the ground station beside the truth it estimated, the mission's transitions, and
// the summary (landed or not and why, touchdown error, prediction errors, detection rate,
// latency). Pure: the driver feeds it; it writes CSV and JSON at the end.
namespace alight::drone_app::sim_platform {

struct FlightRow {
  double t = 0;
  Eigen::Vector3d p_drone = Eigen::Vector3d::Zero();
  double yaw_drone = 0;
  Eigen::Vector4d target = Eigen::Vector4d::Zero();  // plate centre x y z and heading, truth
  Eigen::Vector2d target_v = Eigen::Vector2d::Zero();
  Eigen::Vector3d p_d = Eigen::Vector3d::Zero();
  mission::State state = mission::State::kIdle;
  bool motors_on = false;
  bool detected = false;  // the newest answer applied had a detection
};

struct AnswerRow {
  uint32_t seq = 0;
  double t_capture = 0;
  double t_applied = 0;
  double wall_round_trip_ms = 0;  // frame handed to the link -> its answer back, wall time
  protocol::TargetState answer;
  Eigen::Vector4d truth_at_capture = Eigen::Vector4d::Zero();
  Eigen::Vector3d drone_at_capture = Eigen::Vector3d::Zero();
  mission::State state = mission::State::kIdle;  // the mission's state when the frame was taken
};

struct Event {
  double t = 0;
  mission::State to;
  std::string reason;
};

struct Summary {
  bool landed = false;            // on the platform, motors stopped
  std::string outcome;            // why the run ended, in words
  double time_to_land_s = -1;     // start command to Landed
  double touchdown_error_m = -1;  // horizontal distance, drone to plate centre, at touchdown
  Eigen::Vector2d touchdown_offset = Eigen::Vector2d::Zero();  // in the plate's frame
  double touchdown_speed_mps = -1;  // vertical, relative to the plate
  int answers = 0, frames_sent = 0, answers_lost = 0;
  double detection_rate = 0;        // answers with a detection / answers, over the landing phase
  int prediction_samples = 0;
  // Predicted - truth at the time predicted for, over the answers the drone flew on (Align to
  // Touchdown, and TargetLost and Search between).
  Eigen::Vector2d prediction_mean_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d prediction_rms_m = Eigen::Vector2d::Zero();
  // The paper's figure (its section V-B, figures 10 and 11): truth minus prediction at the
  // same time (the frame's capture), over every answer from the first detection on.
  int paper_samples = 0;
  Eigen::Vector2d paper_error_mean_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d paper_error_rms_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d vision_mean_m = Eigen::Vector2d::Zero();      // measured - truth at capture
  Eigen::Vector2d vision_rms_m = Eigen::Vector2d::Zero();
  double latency_p50_ms = 0, latency_p99_ms = 0;  // wall round trip of a frame
  double sim_time_s = 0;
  // Wall time from the moment simulated time starts (the real-time factor's), and before it the
  // wait for the ground station and its mocap client (their processes' start-up, mostly).
  double wall_time_s = 0;
  double start_wait_s = 0;
  // The drone's control loop, where it ran on its own thread (paced runs), in simulated time.
  std::optional<common::LoopStats> control_loop;
  // The rig as the simulator made it, to judge a calibration from this flight's log by
  // (ground_station calibrate-rig): the camera in the drone's mocap body, the marker in the
  // platform's, the images' stamp offset, the mocap's mean latency and the camera's intrinsics.
  struct Rig {
    Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d T_platform_target = Eigen::Isometry3d::Identity();
    double stamp_offset_s = 0, mocap_latency_s = 0;
    common::CameraModel camera;  // the intrinsics, as the simulator draws through them
  };
  std::optional<Rig> rig;
};

class FlightReport {
 public:
  void add_row(const FlightRow& r) { rows_.push_back(r); }
  void add_answer(const AnswerRow& a) { answers_.push_back(a); }
  void add_event(const Event& e) { events_.push_back(e); }
  void on_touchdown(double t, bool on_platform, const Eigen::Vector2d& offset_in_plate, double vertical_speed);
  void set_start(double t) { start_t_ = t; }
  void set_frames(int sent, int lost) {
    frames_sent_ = sent;
    lost_ = lost;
  }

  Summary summarise(const std::string& outcome, bool landed, double sim_time_s, double wall_time_s,
                    double start_wait_s) const;
  // The truth of the target and of the drone at t, interpolated from the rows.
  std::optional<Eigen::Vector4d> target_truth_at(double t) const;
  std::optional<Eigen::Vector3d> drone_truth_at(double t) const;
  // Fills each answer's truth at its capture, once the rows span the flight.
  void finish();

  // flight.csv, answers.csv, timing.csv, events.csv and summary.json into dir; false with a message on
  // an I/O error.
  bool write(const std::string& dir, const Summary& s, std::string& error) const;
  static std::string to_json(const Summary& s, const std::string& scenario, uint32_t seed);
  void set_scenario(std::string name, uint32_t seed) {
    scenario_ = std::move(name);
    seed_ = seed;
  }

  const std::vector<FlightRow>& rows() const { return rows_; }
  const std::vector<AnswerRow>& answers() const { return answers_; }
  const std::vector<Event>& events() const { return events_; }

 private:
  template <class F>
  auto interpolate(double t, F field) const -> std::optional<std::invoke_result_t<F, const FlightRow&, const FlightRow&, double>>;

  std::vector<FlightRow> rows_;
  std::vector<AnswerRow> answers_;
  std::vector<Event> events_;
  double start_t_ = -1;
  bool touched_ = false;
  double touchdown_t_ = 0, touchdown_speed_ = 0;
  bool touchdown_on_platform_ = false;
  Eigen::Vector2d touchdown_offset_ = Eigen::Vector2d::Zero();
  int frames_sent_ = 0, lost_ = 0;
  std::string scenario_;
  uint32_t seed_ = 0;
};

}  // namespace alight::drone_app::sim_platform
