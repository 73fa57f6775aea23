#include "drone_app/platform/ardrone2/motor_board.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>

namespace alight::drone_app::ardrone2 {

MotorBoard::MotorBoard(MotorBoardParams p, common::Clock& clock, GpioLines& gpio, const hal::Imu& imu)
    : p_(std::move(p)), clock_(clock), gpio_(gpio), imu_(imu), safety_(p_.safety) {}

MotorBoard::~MotorBoard() {
  disarm();
  if (running_.exchange(false) && watchdog_.joinable()) watchdog_.join();
}

void MotorBoard::select_only(int motor) {
  for (int m = 0; m < 4; ++m) {
    const bool selected = motor < 0 || m == motor;
    gpio_.set_output(pins::kMotorSelect1 + m, selected == p_.select_active_high);
  }
}

std::string MotorBoard::init() {
  if (const auto why = port_.open(p_.device, p_.baud); !why.empty()) return "motors: " + why;
  // Clear a fault latched before we started (the flip-flop resets on a low pulse).
  gpio_.set_output(pins::kMotorFaultReset, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  gpio_.set_output(pins::kMotorFaultReset, true);
  gpio_.set_input(pins::kMotorFault);
  for (int m = 0; m < 4; ++m) {
    select_only(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    port_.drain_input();
    const std::array<uint8_t, 1> init_cmd{kMotorCmdInit};
    std::array<uint8_t, 2> reply{};
    if (!port_.write_all(init_cmd)) return "motors: " + p_.device + ": write failed";
    if (!port_.read_exact(reply, p_.reply_timeout_ms)) {
      return "motors: motor " + std::to_string(m + 1) + " did not answer the init command (check its plug, and "
             "ardrone2.motor_select_active_high)";
    }
    if (reply != kMotorInitReply) {
      char text[64];
      std::snprintf(text, sizeof text, "%02x %02x", reply[0], reply[1]);
      return "motors: motor " + std::to_string(m + 1) + " answered " + text + " to the init command, not e0 00";
    }
    const std::array<uint8_t, 1> id{static_cast<uint8_t>(m + 1)};
    if (!port_.write_all(id)) return "motors: " + p_.device + ": write failed";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  select_only(-1);
  const std::array<uint8_t, 1> multicast{kMotorCmdMulticast};
  for (int i = 0; i < kMotorMulticastRepeats; ++i) {
    if (!port_.write_all(multicast)) return "motors: " + p_.device + ": write failed";
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  port_.write_all(encode_speed_frame({0, 0, 0, 0}));
  latched_ = false;
  running_ = true;
  watchdog_ = std::thread([this] { watchdog_loop(); });
  spdlog::info("motors: four controllers up on {}", p_.device);
  return {};
}

MotorSafetyInputs MotorBoard::safety_inputs() {
  MotorSafetyInputs in;
  in.now_ns = clock_.now().count();
  in.imu_calibrated = imu_.calibrated();
  in.fault_line = gpio_.read(pins::kMotorFault).value_or(false);
  in.last_command_ns = last_command_ns_;
  return in;
}

bool MotorBoard::arm() {
  if (!port_.is_open() || latched_) return false;
  auto in = safety_inputs();
  if (const auto why = safety_.arm_refusal(in); !why.empty()) {
    {
      std::lock_guard lock(reason_mu_);
      fault_reason_ = "refused to arm: " + std::string(why);
    }
    latched_ = true;  // the mission must see it, not climb with the motors off
    spdlog::error("motors: {}", fault_reason());
    return false;
  }
  last_command_ns_ = in.now_ns;
  {
    std::lock_guard lock(write_mu_);
    if (killed_) return false;
    armed_ = true;
  }
  gpio_.set_output(pins::kLedGreen, true);
  return true;
}

void MotorBoard::disarm() {
  bool was_armed = false;
  {
    // Under the write lock: a command that read armed_ before this cannot write after the stop.
    std::lock_guard lock(write_mu_);
    was_armed = armed_.exchange(false);
    if (port_.is_open()) port_.write_all(encode_speed_frame({0, 0, 0, 0}));  // every time: a repeated stop costs 5 bytes
  }
  if (was_armed) gpio_.set_output(pins::kLedGreen, false);
}

void MotorBoard::kill() {
  {
    std::lock_guard lock(write_mu_);
    killed_ = true;
  }
  disarm();
  spdlog::warn("motors: killed by the operator; they will not arm again before drone_app restarts");
}

void MotorBoard::command(const std::array<double, 4>& thrust_n) {
  std::array<uint16_t, 4> pwm{};
  for (size_t i = 0; i < 4; ++i) pwm[i] = pwm_from_thrust(thrust_n[i], p_.curve);
  const auto frame = encode_speed_frame(pwm);
  {
    std::lock_guard lock(write_mu_);
    if (!armed_) return;
    port_.write_all(frame);
  }
  last_command_ns_ = clock_.now().count();
}

bool MotorBoard::fault() const { return latched_; }

std::string MotorBoard::fault_reason() const {
  std::lock_guard lock(reason_mu_);
  return fault_reason_;
}

void MotorBoard::watchdog_loop() {
  const auto period = std::chrono::duration<double>(1.0 / p_.watchdog_rate_hz);
  while (running_) {
    std::this_thread::sleep_for(period);
    if (!armed_) continue;
    if (const auto why = safety_.stop_reason(safety_inputs()); !why.empty()) {
      disarm();
      // The reason before the flag: whoever sees fault() must find why.
      {
        std::lock_guard lock(reason_mu_);
        fault_reason_ = std::string(why);
      }
      gpio_.set_output(pins::kLedRed, true);
      latched_ = true;
      spdlog::critical("motors: stopped: {}", why);
    }
  }
}

}  // namespace alight::drone_app::ardrone2
