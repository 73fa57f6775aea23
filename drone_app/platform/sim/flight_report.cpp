#include "drone_app/platform/sim/flight_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/csv_field.hpp"
#include "common/quaternion.hpp"

namespace alight::drone_app::sim_platform {

namespace {

bool landing_phase(mission::State s) {
  return s == mission::State::kAlign || s == mission::State::kDescend || s == mission::State::kTouchdown;
}

bool flies_on_prediction(mission::State s) {
  return landing_phase(s) || s == mission::State::kTargetLost || s == mission::State::kSearch;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

// Mean and RMS of a set of 2-D errors.
void moments(const std::vector<Eigen::Vector2d>& e, Eigen::Vector2d& mean, Eigen::Vector2d& rms) {
  mean.setZero();
  rms.setZero();
  if (e.empty()) return;
  for (const auto& x : e) {
    mean += x;
    rms += x.cwiseProduct(x);
  }
  const double n = static_cast<double>(e.size());
  mean /= n;
  rms = (rms / n).cwiseSqrt();
}

}  // namespace

void FlightReport::on_touchdown(double t, bool on_platform, const Eigen::Vector2d& offset, double vertical_speed) {
  // The last contact counts: the one that ended the flight, not a hop at take-off (the
  // simulated contact does not bounce, so nothing comes after the landing's).
  if (start_t_ < 0) return;
  touched_ = true;
  touchdown_t_ = t;
  touchdown_on_platform_ = on_platform;
  touchdown_offset_ = offset;
  touchdown_speed_ = vertical_speed;
}

template <class F>
auto FlightReport::interpolate(double t, F field) const -> std::optional<std::invoke_result_t<F, const FlightRow&, const FlightRow&, double>> {
  if (rows_.empty() || t < rows_.front().t || t > rows_.back().t) return std::nullopt;
  const auto it = std::lower_bound(rows_.begin(), rows_.end(), t, [](const FlightRow& r, double x) { return r.t < x; });
  if (it == rows_.begin()) return field(*it, *it, 0.0);
  const auto& a = *(it - 1);
  const auto& b = *it;
  return field(a, b, b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0);
}

std::optional<Eigen::Vector4d> FlightReport::target_truth_at(double t) const {
  return interpolate(t, [](const FlightRow& a, const FlightRow& b, double u) {
    Eigen::Vector4d r = a.target + u * (b.target - a.target);
    r[3] = common::wrap_angle(a.target[3] + u * common::wrap_angle(b.target[3] - a.target[3]));
    return r;
  });
}

std::optional<Eigen::Vector3d> FlightReport::drone_truth_at(double t) const {
  return interpolate(t, [](const FlightRow& a, const FlightRow& b, double u) {
    return Eigen::Vector3d(a.p_drone + u * (b.p_drone - a.p_drone));
  });
}

void FlightReport::finish() {
  for (auto& a : answers_) {
    if (const auto t = target_truth_at(a.t_capture)) a.truth_at_capture = *t;
    if (const auto d = drone_truth_at(a.t_capture)) a.drone_at_capture = *d;
  }
}

Summary FlightReport::summarise(const std::string& outcome, bool landed, double sim_time_s,
                                double wall_time_s, double start_wait_s) const {
  Summary s;
  s.outcome = outcome;
  s.landed = landed && touched_ && touchdown_on_platform_;
  s.sim_time_s = sim_time_s;
  s.wall_time_s = wall_time_s;
  s.start_wait_s = start_wait_s;
  for (const auto& e : events_) {
    if (e.to == mission::State::kLanded && start_t_ >= 0) {
      s.time_to_land_s = e.t - start_t_;
      break;
    }
  }
  if (touched_) {
    s.touchdown_offset = touchdown_offset_;
    s.touchdown_error_m = touchdown_offset_.norm();
    s.touchdown_speed_mps = touchdown_speed_;
  }
  s.answers = static_cast<int>(answers_.size());
  s.frames_sent = frames_sent_;
  s.answers_lost = lost_;
  int landing_answers = 0, landing_detected = 0;
  bool seen_detection = false;
  std::vector<Eigen::Vector2d> pred, paper, vis;
  std::vector<double> rtt;
  for (const auto& a : answers_) {
    rtt.push_back(a.wall_round_trip_ms);
    if (landing_phase(a.state)) {
      ++landing_answers;
      landing_detected += a.answer.detected ? 1 : 0;
    }
    seen_detection = seen_detection || a.answer.detected;
    if (a.answer.detected) vis.push_back(a.answer.measured.head<2>() - a.truth_at_capture.head<2>());
    if (seen_detection && a.answer.filter_valid)
      paper.push_back(a.truth_at_capture.head<2>() - a.answer.predicted.head<2>());
    // The prediction is judged where the drone flies on it: from Align to Touchdown and in the
    // target-lost states between (before, the filter is still converging and nothing uses it).
    if (!seen_detection || !a.answer.filter_valid || !flies_on_prediction(a.state)) continue;
    if (const auto truth = target_truth_at(a.t_capture + a.answer.prediction_horizon_s)) {
      pred.push_back(a.answer.predicted.head<2>() - truth->head<2>());
    }
  }
  s.detection_rate = landing_answers > 0 ? static_cast<double>(landing_detected) / landing_answers : 0;
  s.prediction_samples = static_cast<int>(pred.size());
  moments(pred, s.prediction_mean_m, s.prediction_rms_m);
  s.paper_samples = static_cast<int>(paper.size());
  moments(paper, s.paper_error_mean_m, s.paper_error_rms_m);
  moments(vis, s.vision_mean_m, s.vision_rms_m);
  s.latency_p50_ms = percentile(rtt, 0.5);
  s.latency_p99_ms = percentile(rtt, 0.99);
  return s;
}

std::string FlightReport::to_json(const Summary& s, const std::string& scenario, uint32_t seed) {
  // Six significant digits, as the figures deserve. A figure that is not finite (no samples)
  // stays so, and the library writes it as null.
  const auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::strtod(b, nullptr);
  };
  const auto pair = [&](const Eigen::Vector2d& v) {
    return nlohmann::ordered_json::array({num(v.x()), num(v.y())});
  };
  nlohmann::ordered_json j;
  j["scenario"] = scenario;
  j["seed"] = seed;
  j["landed"] = s.landed;
  j["outcome"] = s.outcome;
  j["time_to_land_s"] = num(s.time_to_land_s);
  j["touchdown_error_m"] = num(s.touchdown_error_m);
  j["touchdown_offset_m"] = pair(s.touchdown_offset);
  j["touchdown_speed_mps"] = num(s.touchdown_speed_mps);
  j["frames_sent"] = s.frames_sent;
  j["answers"] = s.answers;
  j["answers_lost"] = s.answers_lost;
  j["detection_rate"] = num(s.detection_rate);
  j["prediction_samples"] = s.prediction_samples;
  j["prediction_mean_m"] = pair(s.prediction_mean_m);
  j["prediction_rms_m"] = pair(s.prediction_rms_m);
  j["paper_samples"] = s.paper_samples;
  j["paper_error_mean_m"] = pair(s.paper_error_mean_m);
  j["paper_error_rms_m"] = pair(s.paper_error_rms_m);
  j["vision_mean_m"] = pair(s.vision_mean_m);
  j["vision_rms_m"] = pair(s.vision_rms_m);
  j["latency_p50_ms"] = num(s.latency_p50_ms);
  j["latency_p99_ms"] = num(s.latency_p99_ms);
  j["sim_time_s"] = num(s.sim_time_s);
  j["wall_time_s"] = num(s.wall_time_s);
  j["start_wait_s"] = num(s.start_wait_s);
  j["real_time_factor"] = num(s.wall_time_s > 0 ? s.sim_time_s / s.wall_time_s : 0);
  j["control_loop"] = nullptr;
  if (const auto& l = s.control_loop) {
    j["control_loop"] = {{"cycles", l->cycles},
                         {"rate_hz", num(l->achieved_rate_hz)},
                         {"jitter_p50_us", num(l->jitter_p50_ns / 1e3)},
                         {"jitter_p99_us", num(l->jitter_p99_ns / 1e3)},
                         {"jitter_max_us", num(l->jitter_max_ns / 1e3)},
                         {"overruns", l->overruns},
                         {"skipped", l->skipped}};
  }
  j["rig_truth"] = nullptr;
  if (const auto& r = s.rig) {
    const auto pose = [&](const Eigen::Isometry3d& T) {
      const Eigen::Quaterniond q(T.linear());
      const Eigen::Vector3d t = T.translation();
      return nlohmann::ordered_json{{"q", {num(q.w()), num(q.x()), num(q.y()), num(q.z())}},
                                    {"t", {num(t.x()), num(t.y()), num(t.z())}}};
    };
    const auto& c = r->camera;
    j["rig_truth"] = {{"body_cam", pose(r->T_body_cam)},
                      {"platform_target", pose(r->T_platform_target)},
                      {"stamp_offset_s", num(r->stamp_offset_s)},
                      {"mocap_latency_s", num(r->mocap_latency_s)},
                      {"camera",
                       {{"fx", num(c.fx)},
                        {"fy", num(c.fy)},
                        {"cx", num(c.cx)},
                        {"cy", num(c.cy)},
                        {"k1", num(c.dist[0])},
                        {"k2", num(c.dist[1])}}}};
  }
  // Bytes that are not UTF-8 (a scenario file's name is the user's) are replaced, not refused.
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

bool FlightReport::write(const std::string& dir, const Summary& s, std::string& error) const {
  auto open = [&](const std::string& name, std::ofstream& f) {
    f.open(dir + "/" + name);
    if (!f) error = "cannot write " + dir + "/" + name;
    return static_cast<bool>(f);
  };
  std::ofstream f;
  if (!open("flight.csv", f)) return false;
  f << "t,x,y,z,yaw,target_x,target_y,target_z,target_psi,target_vx,target_vy,x_d,y_d,z_d,state,motors_on,detected\n";
  char b[512];
  for (const auto& r : rows_) {
    std::snprintf(b, sizeof b, "%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.5f,%.5f,%.5f,%s,%d,%d\n", r.t,
                  r.p_drone.x(), r.p_drone.y(), r.p_drone.z(), r.yaw_drone, r.target[0], r.target[1], r.target[2],
                  r.target[3], r.target_v.x(), r.target_v.y(), r.p_d.x(), r.p_d.y(), r.p_d.z(),
                  std::string(mission::name(r.state)).c_str(), r.motors_on ? 1 : 0, r.detected ? 1 : 0);
    f << b;
  }
  f.close();
  if (!open("answers.csv", f)) return false;
  // Wall-clock figures go to timing.csv, so that the other files of a lockstep run are the
  // same, byte for byte, every time it is flown with the same seed.
  f << "seq,t_capture,t_applied,state,detected,filter_valid,marker_id,meas_x,meas_y,meas_z,meas_psi,"
       "pred_x,pred_y,pred_z,pred_psi,pred_vx,pred_vy,pred_vz,pred_omega,horizon_s,sigma_x,sigma_y,"
       "truth_x,truth_y,truth_z,truth_psi,drone_x,drone_y,drone_z\n";
  for (const auto& a : answers_) {
    const auto& t = a.answer;
    std::snprintf(b, sizeof b,
                  "%u,%.4f,%.4f,%s,%d,%d,%u,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,"
                  "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n",
                  a.seq, a.t_capture, a.t_applied, std::string(mission::name(a.state)).c_str(),
                  t.detected ? 1 : 0, t.filter_valid ? 1 : 0, static_cast<unsigned>(t.marker_id), t.measured[0],
                  t.measured[1], t.measured[2], t.measured[3], t.predicted[0], t.predicted[1], t.predicted[2],
                  t.predicted[3], t.predicted[4], t.predicted[5], t.predicted[6], t.predicted[7], t.prediction_horizon_s,
                  std::sqrt(std::max(0.0, t.covariance_diag[0])), std::sqrt(std::max(0.0, t.covariance_diag[1])),
                  a.truth_at_capture[0], a.truth_at_capture[1], a.truth_at_capture[2],
                  a.truth_at_capture[3], a.drone_at_capture.x(), a.drone_at_capture.y(), a.drone_at_capture.z());
    f << b;
  }
  f.close();
  if (!open("timing.csv", f)) return false;
  f << "seq,round_trip_ms,ground_ms,detect_ms\n";
  for (const auto& a : answers_) {
    std::snprintf(b, sizeof b, "%u,%.3f,%.3f,%.3f\n", a.seq, a.wall_round_trip_ms, a.answer.total_ns / 1e6,
                  a.answer.detect_ns / 1e6);
    f << b;
  }
  f.close();
  if (!open("events.csv", f)) return false;
  f << "t,state,reason\n";
  for (const auto& e : events_) {
    f << e.t << "," << mission::name(e.to) << "," << common::csv_field(e.reason) << "\n";
  }
  f.close();
  if (!open("summary.json", f)) return false;
  f << to_json(s, scenario_, seed_);
  return static_cast<bool>(f);
}

}  // namespace alight::drone_app::sim_platform
