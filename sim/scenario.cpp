#include "sim/scenario.hpp"

#include <cmath>
#include <random>

#include "common/quaternion.hpp"

namespace alight::sim {

namespace {

struct ScenarioFlat {
  std::string name, description, kf;
  double duration_s, start_after_s, link_latency_s, link_latency_p99_s, answer_loss, start_jitter_m,
      speed_jitter;
  int seed;
  bool moving_platform, paced_delays;
  Eigen::Vector3d drone_start;
};

struct VehicleFlat {
  Eigen::Vector3d start;
  double plate_height_m, plate_half_m, max_accel_mps2, bob_amplitude_deg, bob_frequency_hz;
  std::vector<double> duration_s, speed_mps, yaw_rate_rps;
};

struct CameraFlat {
  double rate_hz, exposure_s, blur_step_px, defocus_sigma_px, noise_sigma, stamp_offset_s,
      stamp_jitter_s;
  double readout_s, shot_noise, vignetting, light_gradient, light_angle_deg, vibration_px,
      vibration_hz;
  int max_blur_subframes, jpeg_quality;
  std::vector<double> occlusion_start_s, occlusion_duration_s, occlusion_rect;
  std::vector<double> exposure_start_s, exposure_duration_s, exposure_gain;
};

struct MocapFlat {
  double rate_hz, position_noise_m, angle_noise_rad, dropout_probability, dropout_mean_s, latency_s,
      latency_jitter_s, drone_lost_below_m;
  Eigen::Vector3d drone_rotation_deg, drone_offset_m, platform_rotation_deg, platform_offset_m;
};

struct CameraErrorsFlat {
  double focal_scale;
  Eigen::Vector2d principal_point_px;
  Eigen::Matrix<double, 5, 1> distortion;
  Eigen::Vector3d mount_rotation_deg, mount_offset_m;
};

using common::kRadPerDeg;

struct WindFlat {
  Eigen::Vector3d mean_mps;
  double gust_sigma_mps, gust_tau_s;
};

struct AirframeFlat {
  bool ground_effect;
  double rotor_radius_m, thrust_loss_empty;
  double mass_kg, arm_m, yaw_per_thrust_m, motor_tau_s, max_motor_n, gravity;
  Eigen::Vector3d inertia, drag;
  double gyro_noise, accel_noise, gyro_bias, gyro_bias_walk, accel_bias, accel_bias_walk, sonar_noise_m, sonar_dead_below_m;
};

bool all_non_negative(const std::vector<double>& v) {
  for (double x : v) {
    if (!(x >= 0)) return false;
  }
  return true;
}

const common::ParamTable<ScenarioFlat>& scenario_table() {
  static const auto table = [] {
    using F = ScenarioFlat;
    common::ParamTable<F> t("scenario");
    t.add("name", &F::name, std::string("unnamed"), "",
          "short name, used in run directories and reports")
        .add("description", &F::description, std::string(), "",
             "one line on what the scenario tests")
        .add("duration_s", &F::duration_s, 90.0, "s",
             "simulated time after which a run that has not landed fails", {1.0, 3600.0})
        .add("seed", &F::seed, 1, "", "random seed of every noise source (a campaign varies it)",
             {0, 2147483647})
        .add("moving_platform", &F::moving_platform, false, "",
             "fly the moving-platform experiment (track on mocap while the filter converges)")
        .add("start_after_s", &F::start_after_s, 1.0, "s", "when the start command is given",
             {0.0, 60.0})
        .add("kf", &F::kf, std::string("kf_paper_static.yaml"), "",
             "the ground station's filter preset (relative to config/)")
        .add("link_latency_s", &F::link_latency_s, 0.02, "s",
             "lockstep: an answer is applied this long after its frame's capture (the median, with "
             "link_latency_p99_s)",
             {0.0, 1.0})
        .add("link_latency_p99_s", &F::link_latency_p99_s, 0.0, "s",
             "lockstep: the 99th percentile of that delay, drawn per answer from a log-normal (0: "
             "always the median)",
             {0.0, 5.0})
        .add("answer_loss", &F::answer_loss, 0.0, "",
             "lockstep: the share of answers lost on the link", {0.0, 1.0})
        .add("paced_delays", &F::paced_delays, false, "",
             "paced runs too: answers no sooner than the link's delay after their capture, "
             "answer_loss of them lost, and "
             "the mocap server holding each sample back by mocap_sim.latency_s (on top of the "
             "sockets' own)")
        .add("drone_start", &F::drone_start, Eigen::Vector3d(0, 0, 0), "m, m, rad",
             "where the drone starts on the floor: x, y and yaw", {-100.0, 100.0})
        .add("start_jitter_m", &F::start_jitter_m, 0.1, "m",
             "each seed moves the drone's start by up to this in x and y", {0.0, 2.0})
        .add("speed_jitter", &F::speed_jitter, 0.1, "",
             "each seed scales the vehicle's speeds by up to this fraction", {0.0, 0.5});
    t.require(
        "link_latency_p99_s",
        [](const F& f) {
          return f.link_latency_p99_s == 0 || f.link_latency_p99_s >= f.link_latency_s;
        },
        "0, or at least link_latency_s");
    return t;
  }();
  return table;
}

const common::ParamTable<VehicleFlat>& vehicle_table() {
  static const auto table = [] {
    using F = VehicleFlat;
    common::ParamTable<F> t("vehicle");
    t.add("start", &F::start, Eigen::Vector3d(0.5, -0.5, 0), "m, m, rad",
          "plate centre x, y and heading at the start", {-100.0, 100.0})
        .add("plate_height_m", &F::plate_height_m, 0.2, "m", "plate top above the floor",
             {0.0, 2.0})
        .add("plate_half_m", &F::plate_half_m, 0.30, "m", "half the side of the square plate",
             {0.05, 2.0})
        .add("max_accel_mps2", &F::max_accel_mps2, 0.5, "m/s^2",
             "how fast the vehicle changes speed", {0.01, 10.0})
        .add("bob_amplitude_deg", &F::bob_amplitude_deg, 0.0, "deg",
             "the plate rocks on the suspension by up to this about its x and y axes (0: level)",
             {0.0, 10.0})
        .add("bob_frequency_hz", &F::bob_frequency_hz, 2.0, "Hz",
             "how fast it rocks about x (about y at 0.7 of it)", {0.01, 20.0})
        .add("segment_duration_s", &F::duration_s, std::vector<double>{}, "s",
             "the route: how long each segment lasts (the vehicle stops after the last)")
        .add("segment_speed_mps", &F::speed_mps, std::vector<double>{}, "m/s",
             "speed of each segment", {-3.0, 3.0})
        .add("segment_yaw_rate_rps", &F::yaw_rate_rps, std::vector<double>{}, "rad/s",
             "turn rate of each segment", {-2.0, 2.0});
    t.require("segment_duration_s", [](const F& f) { return all_non_negative(f.duration_s); }, "durations >= 0")
        .require("segment_speed_mps",
                 [](const F& f) { return f.speed_mps.size() == f.duration_s.size() && f.yaw_rate_rps.size() == f.duration_s.size(); },
                 "as many speeds and yaw rates as segment durations");
    return t;
  }();
  return table;
}

const common::ParamTable<CameraFlat>& camera_table() {
  static const auto table = [] {
    using F = CameraFlat;
    const CameraSimParams d;
    common::ParamTable<F> t("camera_sim");
    t.add("rate_hz", &F::rate_hz, d.rate_hz, "Hz", "frame rate", {1.0, 240.0})
        .add("exposure_s", &F::exposure_s, d.exposure_s, "s", "shutter time (motion blur)",
             {0.0, 0.05})
        .add("max_blur_subframes", &F::max_blur_subframes, d.max_blur_subframes, "",
             "poses averaged per exposure, at most", {1, 32})
        .add("blur_step_px", &F::blur_step_px, d.blur_step_px, "px",
             "image motion per blur subframe", {0.1, 10.0})
        .add("defocus_sigma_px", &F::defocus_sigma_px, d.defocus_sigma_px, "px", "Gaussian defocus",
             {0.0, 5.0})
        .add("noise_sigma", &F::noise_sigma, d.noise_sigma, "grey levels", "sensor noise",
             {0.0, 60.0})
        .add("stamp_offset_s", &F::stamp_offset_s, 0.0, "s",
             "an image's capture stamp minus its true mid-exposure (a V4L2 buffer is stamped at "
             "the end of readout)",
             {-0.2, 0.2})
        .add("stamp_jitter_s", &F::stamp_jitter_s, 0.0, "s",
             "the stamp's scatter about that (1 sigma)", {0.0, 0.05})
        .add("readout_s", &F::readout_s, d.readout_s, "s",
             "a rolling shutter: the last row starts its exposure this long after the first (0: a "
             "global shutter)",
             {0.0, 0.05})
        .add("shot_noise", &F::shot_noise, d.shot_noise, "grey levels^2 per grey level",
             "photon noise: a pixel's variance grows by this per grey level of its value "
             "(noise_sigma is the read noise)",
             {0.0, 10.0})
        .add("vignetting", &F::vignetting, d.vignetting, "",
             "the share of brightness lost at the image's corners", {0.0, 0.9})
        .add("light_gradient", &F::light_gradient, d.light_gradient, "",
             "the share brighter at the image's edge towards the light than at its centre (darker "
             "opposite)",
             {0.0, 0.9})
        .add("light_angle_deg", &F::light_angle_deg, 0.0, "deg",
             "the light's direction in the image, from +x (right) towards +y (down)",
             {-360.0, 360.0})
        .add("jpeg_quality", &F::jpeg_quality, d.jpeg_quality, "",
             "the quality of the JPEG frames the drone sends", {10, 100})
        .add(
            "vibration_px", &F::vibration_px, d.vibration_px, "px",
            "the airframe's vibration: the image shakes by this much RMS on each axis (and smears)",
            {0.0, 20.0})
        .add("vibration_hz", &F::vibration_hz, d.vibration_hz, "Hz", "the vibration's frequency",
             {0.1, 500.0})
        .add("occlusion_start_s", &F::occlusion_start_s, std::vector<double>{}, "s",
             "when each occluder appears")
        .add("occlusion_duration_s", &F::occlusion_duration_s, std::vector<double>{}, "s",
             "how long each stays")
        .add("occlusion_rect", &F::occlusion_rect, std::vector<double>{}, "",
             "x0 y0 x1 y1 of each occluder as fractions of the image, four numbers each",
             {0.0, 1.0})
        .add("exposure_start_s", &F::exposure_start_s, std::vector<double>{}, "s",
             "when each exposure change begins")
        .add("exposure_duration_s", &F::exposure_duration_s, std::vector<double>{}, "s",
             "how long each lasts")
        .add("exposure_gain", &F::exposure_gain, std::vector<double>{}, "",
             "brightness factor of each", {0.05, 3.0});
    t.require(
         "occlusion_rect",
         [](const F& f) {
           return f.occlusion_duration_s.size() == f.occlusion_start_s.size() &&
                  f.occlusion_rect.size() == 4 * f.occlusion_start_s.size() &&
                  all_non_negative(f.occlusion_duration_s);
         },
         "one duration and four rectangle numbers per occlusion_start_s entry")
        .require(
            "exposure_gain",
            [](const F& f) {
              return f.exposure_duration_s.size() == f.exposure_start_s.size() &&
                     f.exposure_gain.size() == f.exposure_start_s.size() &&
                     all_non_negative(f.exposure_duration_s);
            },
            "one duration and one gain per exposure_start_s entry")
        .require(
            "exposure_s", [](const F& f) { return f.exposure_s < 1.0 / f.rate_hz; },
            "less than one frame period")
        .require(
            "readout_s", [](const F& f) { return f.readout_s < 1.0 / f.rate_hz; },
            "less than one frame period");
    return t;
  }();
  return table;
}

const common::ParamTable<MocapFlat>& mocap_table() {
  static const auto table = [] {
    using F = MocapFlat;
    const protocol::vrpn::FeedParams d;
    common::ParamTable<F> t("mocap_sim");
    t.add("rate_hz", &F::rate_hz, d.rate_hz, "Hz", "samples per second of each body", {1.0, 1000.0})
        .add("position_noise_m", &F::position_noise_m, d.position_noise_m, "m",
             "noise of each position axis", {0.0, 0.5})
        .add("angle_noise_rad", &F::angle_noise_rad, d.angle_noise_rad, "rad",
             "noise of each attitude axis", {0.0, 0.5})
        .add("dropout_probability", &F::dropout_probability, d.dropout_probability, "",
             "chance that a due sample starts a dropout", {0.0, 1.0})
        .add("dropout_mean_s", &F::dropout_mean_s, d.dropout_mean_s, "s", "mean dropout length",
             {0.0, 10.0})
        .add("latency_s", &F::latency_s, 0.005, "s", "lockstep: delay from a sample to the drone",
             {0.0, 1.0})
        .add("latency_jitter_s", &F::latency_jitter_s, 0.0, "s",
             "lockstep: that delay's scatter (1 sigma, at least 0 and in order, as a mocap stream "
             "arrives)",
             {0.0, 0.1})
        .add("drone_body_rotation_deg", &F::drone_rotation_deg, Eigen::Vector3d(0, 0, 0), "deg",
             "the drone's rigid body against the airframe: roll, pitch, yaw (a body defined by "
             "hand is off by 0.5-2)",
             {-30.0, 30.0})
        .add("drone_body_offset_m", &F::drone_offset_m, Eigen::Vector3d(0, 0, 0), "m",
             "the drone's rigid body origin in the airframe's frame (forward, right, down)",
             {-0.5, 0.5})
        .add("platform_body_rotation_deg", &F::platform_rotation_deg, Eigen::Vector3d(0, 0, 0),
             "deg", "the platform's rigid body against the plate: roll, pitch, yaw", {-30.0, 30.0})
        .add("platform_body_offset_m", &F::platform_offset_m, Eigen::Vector3d(0, 0, 0), "m",
             "the platform's rigid body origin against the marker's centre, in the plate's frame "
             "(x along the heading)",
             {-0.5, 0.5})
        .add("drone_lost_below_m", &F::drone_lost_below_m, 0.0, "m",
             "the drone's body is lost for good once it comes down through this height after being "
             "above it (0: never)",
             {0.0, 10.0});
    return t;
  }();
  return table;
}

const common::ParamTable<CameraErrorsFlat>& camera_errors_table() {
  static const auto table = [] {
    using F = CameraErrorsFlat;
    common::ParamTable<F> t("camera_errors");
    t.add("focal_scale", &F::focal_scale, 0.0, "",
          "the true focal length against the calibration file's, as a fraction", {-0.3, 0.3})
        .add("principal_point_px", &F::principal_point_px, Eigen::Vector2d(0, 0), "px",
             "the true principal point minus the file's (x, y)", {-50.0, 50.0})
        .add("distortion", &F::distortion, Eigen::Matrix<double, 5, 1>::Zero().eval(), "",
             "added to the file's distortion coefficients (k1, k2, p1, p2, k3)", {-1.0, 1.0})
        .add("mount_rotation_deg", &F::mount_rotation_deg, Eigen::Vector3d(0, 0, 0), "deg",
             "the true mount against the camera section's: roll, pitch, yaw in the body frame",
             {-30.0, 30.0})
        .add("mount_offset_m", &F::mount_offset_m, Eigen::Vector3d(0, 0, 0), "m",
             "the true camera centre minus the camera section's, in the body frame", {-0.2, 0.2});
    return t;
  }();
  return table;
}

const common::ParamTable<WindFlat>& wind_table() {
  static const auto table = [] {
    using F = WindFlat;
    const WindParams d;
    common::ParamTable<F> t("wind");
    t.add("mean_mps", &F::mean_mps, d.mean_mps, "m/s",
          "the mean wind in the world's axes (x, y, z down)", {-10.0, 10.0})
        .add("gust_sigma_mps", &F::gust_sigma_mps, d.gust_sigma_mps, "m/s",
             "the gusts' spread on each horizontal axis (a third of it vertically); 0: a steady "
             "wind",
             {0.0, 5.0})
        .add("gust_tau_s", &F::gust_tau_s, d.gust_tau_s, "s",
             "how long a gust lasts (its correlation time)", {0.05, 60.0});
    return t;
  }();
  return table;
}

const common::ParamTable<AirframeFlat>& airframe_table() {
  static const auto table = [] {
    using F = AirframeFlat;
    const QuadrotorParams q;
    const ImuParams i;
    common::ParamTable<F> t("airframe");
    t.add("mass_kg", &F::mass_kg, q.mass_kg, "kg", "true mass (the controller has its own figure)",
          {0.05, 20.0})
        .add("inertia", &F::inertia, q.inertia, "kg m^2", "principal inertia (x y z)", {1e-6, 10.0})
        .add("arm_m", &F::arm_m, q.arm_m, "m", "centre to motor", {0.02, 2.0})
        .add("yaw_per_thrust_m", &F::yaw_per_thrust_m, q.yaw_per_thrust_m, "m",
             "rotor reaction torque per newton", {1e-5, 0.2})
        .add("motor_tau_s", &F::motor_tau_s, q.motor_tau_s, "s", "motor lag", {0.001, 1.0})
        .add("max_motor_n", &F::max_motor_n, q.max_motor_n, "N", "most thrust of a motor",
             {0.01, 100.0})
        .add("gravity", &F::gravity, q.gravity, "m/s^2", "local gravity", {9.7, 9.9})
        .add("drag", &F::drag, q.drag, "N s/m", "linear drag (body x y z)", {0.0, 10.0})
        .add("gyro_noise", &F::gyro_noise, i.gyro_noise_rad_s, "rad/s",
             "gyro white noise per sample", {0.0, 1.0})
        .add("accel_noise", &F::accel_noise, i.accel_noise_mps2, "m/s^2",
             "accelerometer white noise", {0.0, 5.0})
        .add("gyro_bias", &F::gyro_bias, i.gyro_bias_rad_s, "rad/s", "initial gyro bias (1 sigma)",
             {0.0, 1.0})
        .add("gyro_bias_walk", &F::gyro_bias_walk, i.gyro_bias_walk, "rad/s/sqrt(s)",
             "gyro bias random walk", {0.0, 0.1})
        .add("accel_bias", &F::accel_bias, i.accel_bias_mps2, "m/s^2", "initial accelerometer bias",
             {0.0, 2.0})
        .add("accel_bias_walk", &F::accel_bias_walk, i.accel_bias_walk, "m/s^2/sqrt(s)",
             "accelerometer bias walk", {0.0, 0.5})
        .add("sonar_noise_m", &F::sonar_noise_m, 0.005, "m", "sonar noise", {0.0, 0.5})
        .add("sonar_dead_below_m", &F::sonar_dead_below_m, 0.0, "m",
             "the sonar answers no more echoes once it reads below this after reading above it (0: "
             "never)",
             {0.0, 10.0})
        .add("ground_effect", &F::ground_effect, false, "",
             "the rotors' thrust grows near the surface below (Cheeseman-Bennett, over "
             "rotor_radius_m)")
        .add("rotor_radius_m", &F::rotor_radius_m, 0.1, "m",
             "a propeller's radius, for the ground effect", {0.01, 1.0})
        .add("thrust_loss_empty", &F::thrust_loss_empty, 0.0, "",
             "the share of its thrust a motor loses as the battery sags, reached when it is empty "
             "(linear in the charge)",
             {0.0, 0.5});
    return t;
  }();
  return table;
}

}  // namespace

Scenario with_seed_variation(const Scenario& s) {
  Scenario v = s;
  std::mt19937 rng(s.seed * 7919u + 6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  v.drone_start.x() += s.start_jitter_m * u(rng);
  v.drone_start.y() += s.start_jitter_m * u(rng);
  const double k = 1.0 + s.speed_jitter * u(rng);
  for (auto& seg : v.vehicle.segments) seg.speed_mps *= k;
  return v;
}

const std::vector<std::string>& scenario_sections() {
  static const std::vector<std::string> s{"scenario",   "vehicle",   "camera",   "camera_errors",
                                          "camera_sim", "mocap_sim", "airframe", "wind"};
  return s;
}

std::string describe_scenario_params() {
  return scenario_table().describe() + vehicle_table().describe() +
         common::camera_param_table().describe() + camera_errors_table().describe() +
         camera_table().describe() + mocap_table().describe() + airframe_table().describe() +
         wind_table().describe();
}

Scenario load_scenario(common::Config& cfg) {
  Scenario s;
  const auto sc = cfg.get(scenario_table());
  s.name = sc.name;
  s.description = sc.description;
  s.duration_s = sc.duration_s;
  s.seed = static_cast<uint32_t>(sc.seed);
  s.moving_platform = sc.moving_platform;
  s.start_after_s = sc.start_after_s;
  s.kf = sc.kf;
  s.link_latency_s = sc.link_latency_s;
  s.link_latency_p99_s = sc.link_latency_p99_s;
  s.answer_loss = sc.answer_loss;
  s.paced_delays = sc.paced_delays;
  s.drone_start = sc.drone_start;
  s.start_jitter_m = sc.start_jitter_m;
  s.speed_jitter = sc.speed_jitter;

  const auto v = cfg.get(vehicle_table());
  s.vehicle.start = v.start;
  s.vehicle.plate_height_m = v.plate_height_m;
  s.vehicle.plate_half_m = v.plate_half_m;
  s.vehicle.max_accel_mps2 = v.max_accel_mps2;
  s.vehicle.bob_amplitude_rad = v.bob_amplitude_deg * kRadPerDeg;
  s.vehicle.bob_frequency_hz = v.bob_frequency_hz;
  for (size_t i = 0; i < v.duration_s.size(); ++i) s.vehicle.segments.push_back({v.duration_s[i], v.speed_mps[i], v.yaw_rate_rps[i]});

  s.camera_files = cfg.get(common::camera_param_table());
  const auto e = cfg.get(camera_errors_table());
  s.camera_errors.focal_scale = e.focal_scale;
  s.camera_errors.principal_point_px = e.principal_point_px;
  for (int i = 0; i < 5; ++i) s.camera_errors.distortion[static_cast<size_t>(i)] = e.distortion[i];
  s.camera_errors.mount_rotation_rad = e.mount_rotation_deg * kRadPerDeg;
  s.camera_errors.mount_offset_m = e.mount_offset_m;
  const auto c = cfg.get(camera_table());
  s.camera.rate_hz = c.rate_hz;
  s.camera.exposure_s = c.exposure_s;
  s.camera.max_blur_subframes = c.max_blur_subframes;
  s.camera.blur_step_px = c.blur_step_px;
  s.camera.defocus_sigma_px = c.defocus_sigma_px;
  s.camera.noise_sigma = c.noise_sigma;
  s.camera.readout_s = c.readout_s;
  s.camera.shot_noise = c.shot_noise;
  s.camera.vignetting = c.vignetting;
  s.camera.light_gradient = c.light_gradient;
  s.camera.light_angle_rad = c.light_angle_deg * kRadPerDeg;
  s.camera.jpeg_quality = c.jpeg_quality;
  s.camera.vibration_px = c.vibration_px;
  s.camera.vibration_hz = c.vibration_hz;
  s.stamp_offset_s = c.stamp_offset_s;
  s.stamp_jitter_s = c.stamp_jitter_s;
  for (size_t i = 0; i < c.occlusion_start_s.size(); ++i) {
    s.camera.occlusions.push_back({c.occlusion_start_s[i], c.occlusion_duration_s[i],
                                   Eigen::Vector4d(c.occlusion_rect[4 * i], c.occlusion_rect[4 * i + 1],
                                                   c.occlusion_rect[4 * i + 2], c.occlusion_rect[4 * i + 3])});
  }
  for (size_t i = 0; i < c.exposure_start_s.size(); ++i) {
    s.camera.exposure_changes.push_back({c.exposure_start_s[i], c.exposure_duration_s[i], c.exposure_gain[i]});
  }

  const auto m = cfg.get(mocap_table());
  s.mocap.rate_hz = m.rate_hz;
  s.mocap.position_noise_m = m.position_noise_m;
  s.mocap.angle_noise_rad = m.angle_noise_rad;
  s.mocap.dropout_probability = m.dropout_probability;
  s.mocap.dropout_mean_s = m.dropout_mean_s;
  s.mocap_latency_s = m.latency_s;
  s.mocap_latency_jitter_s = m.latency_jitter_s;
  s.drone_pivot = {m.drone_rotation_deg * kRadPerDeg, m.drone_offset_m};
  s.platform_pivot = {m.platform_rotation_deg * kRadPerDeg, m.platform_offset_m};
  s.drone_mocap_lost_below_m = m.drone_lost_below_m;

  const auto a = cfg.get(airframe_table());
  s.airframe.mass_kg = a.mass_kg;
  s.airframe.inertia = a.inertia;
  s.airframe.arm_m = a.arm_m;
  s.airframe.yaw_per_thrust_m = a.yaw_per_thrust_m;
  s.airframe.motor_tau_s = a.motor_tau_s;
  s.airframe.max_motor_n = a.max_motor_n;
  s.airframe.gravity = a.gravity;
  s.airframe.drag = a.drag;
  s.imu = {a.gyro_noise, a.accel_noise, a.gyro_bias, a.gyro_bias_walk, a.accel_bias, a.accel_bias_walk};
  s.sonar_noise_m = a.sonar_noise_m;
  s.sonar_dead_below_m = a.sonar_dead_below_m;
  s.ground_effect = a.ground_effect;
  s.rotor_radius_m = a.rotor_radius_m;
  s.thrust_loss_empty = a.thrust_loss_empty;
  const auto w = cfg.get(wind_table());
  s.wind = {w.mean_mps, w.gust_sigma_mps, w.gust_tau_s};
  return s;
}

}  // namespace alight::sim
