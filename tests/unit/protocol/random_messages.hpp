#pragma once

#include <random>

#include "protocol/messages.hpp"

// Random, valid contents for every message type, for property-style round trips.
namespace alight::protocol::testing {

class RandomMessages {
 public:
  explicit RandomMessages(uint32_t seed) : rng_(seed) {}

  double real(double lo = -1e3, double hi = 1e3) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  float realf() { return static_cast<float>(real()); }
  template <class T>
  T integer(T lo, T hi) {
    return static_cast<T>(std::uniform_int_distribution<int64_t>(lo, hi)(rng_));
  }
  bool coin() { return integer<int>(0, 1) == 1; }
  std::string text(size_t max) {
    std::string s(integer<size_t>(0, max), ' ');
    for (auto& c : s) c = static_cast<char>(integer<int>(32, 126));
    return s;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec() {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = real();
    return v;
  }

  Hello hello() {
    Hello m;
    m.role = static_cast<Role>(integer<int>(1, 3));
    m.drone_id = text(64);
    m.camera_model_id = text(64);
    m.software = text(64);
    return m;
  }
  Heartbeat heartbeat() {
    return {integer<int64_t>(0, INT64_MAX / 2), integer<int64_t>(0, INT64_MAX / 2), integer<int64_t>(0, 1000000000)};
  }
  ImageFrame image(uint16_t max_side = 64) {
    ImageFrame m;
    m.capture_time_ns = integer<int64_t>(INT64_MIN / 2, INT64_MAX / 2);
    m.frame_seq = integer<uint32_t>(0, UINT32_MAX);
    m.width = static_cast<uint16_t>(2 * integer<int>(1, max_side / 2));
    m.height = integer<uint16_t>(1, max_side);
    m.format = static_cast<PixelFormat>(integer<int>(1, 3));
    m.pose_valid = coin();
    m.altitude_valid = coin();
    m.p_world_body = vec<3>();
    m.q_world_body = Eigen::Quaterniond(real(), real(), real(), real()).normalized();
    m.v_world_body = vec<3>();
    m.altitude_m = real(0, 10);
    size_t n = size_t{m.width} * m.height;
    if (m.format == PixelFormat::kUyvy) n *= 2;
    if (m.format == PixelFormat::kJpeg) n = integer<size_t>(4, 5000);
    m.pixels.resize(n);
    for (auto& p : m.pixels) p = integer<uint8_t>(0, 255);
    m.target_pose_valid = coin();
    m.p_world_target = vec<3>();
    m.q_world_target = Eigen::Quaterniond(real(), real(), real(), real()).normalized();
    return m;
  }
  TargetState target() {
    TargetState m;
    m.capture_time_ns = integer<int64_t>(0, INT64_MAX / 2);
    m.frame_seq = integer<uint32_t>(0, UINT32_MAX);
    m.detected = coin();
    m.filter_valid = coin();
    m.marker_used = static_cast<MarkerUsed>(integer<int>(0, 3));
    m.marker_id = integer<uint16_t>(0, 999);
    m.measured = vec<4>();
    m.filtered = vec<8>();
    m.predicted = vec<8>();
    m.prediction_steps = integer<uint8_t>(0, 255);
    m.prediction_horizon_s = real(0, 1);
    m.covariance_diag = vec<8>();
    m.decode_ns = integer<int64_t>(0, 1000000);
    m.detect_ns = integer<int64_t>(0, 1000000);
    m.pose_ns = integer<int64_t>(0, 1000000);
    m.filter_ns = integer<int64_t>(0, 1000000);
    m.total_ns = integer<int64_t>(0, 1000000);
    return m;
  }
  Telemetry telemetry() {
    Telemetry m;
    m.time_ns = integer<int64_t>(0, INT64_MAX / 2);
    m.mission_phase = integer<uint8_t>(0, 20);
    m.phase_name = text(32);
    m.last_transition = text(160);
    m.loop_rate_hz = realf();
    m.loop_jitter_p50_us = realf();
    m.loop_jitter_p99_us = realf();
    m.loop_jitter_max_us = realf();
    m.loop_overruns = integer<uint32_t>(0, UINT32_MAX);
    m.battery_v = realf();
    m.battery_fraction = realf();
    m.link_rtt_ms = realf();
    return m;
  }
  Command command() {
    return {integer<uint32_t>(0, UINT32_MAX), static_cast<CommandKind>(integer<int>(1, 4)), text(64)};
  }
  CommandAck ack() {
    return {integer<uint32_t>(0, UINT32_MAX), static_cast<CommandKind>(integer<int>(1, 4)), coin(), text(160)};
  }
  Message any() {
    switch (integer<int>(0, 6)) {
      case 0: return hello();
      case 1: return heartbeat();
      case 2: return image();
      case 3: return target();
      case 4: return telemetry();
      case 5: return command();
      default: return ack();
    }
  }
  std::mt19937& rng() { return rng_; }

 private:
  std::mt19937 rng_;
};

}  // namespace alight::protocol::testing
