#pragma once

#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "common/clock.hpp"
#include "drone_app/hal/hal.hpp"

namespace alight::drone_app::ardrone2 {

struct BatteryParams {
  std::string device = "/dev/i2c-1";
  double empty_v = 9.6;   // 3S LiPo under load
  double full_v = 12.4;
  double period_s = 1.0;
};

// The battery voltage from the TWL4030's MADC, converted once a period on its own thread.
class Twl4030Battery final : public hal::Battery {
 public:
  Twl4030Battery(BatteryParams p, common::Clock& clock) : p_(std::move(p)), clock_(clock) {}
  ~Twl4030Battery() override;
  Twl4030Battery(const Twl4030Battery&) = delete;
  Twl4030Battery& operator=(const Twl4030Battery&) = delete;

  std::string start();  // opens the bus and sets the ADC up; empty on success
  void stop();
  std::optional<hal::BatterySample> latest() override;

 private:
  bool write_reg(uint8_t slave, uint8_t reg, uint8_t value);
  std::optional<uint8_t> read_reg(uint8_t slave, uint8_t reg);
  void loop();

  BatteryParams p_;
  common::Clock& clock_;
  int fd_ = -1;
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::mutex mu_;
  std::optional<hal::BatterySample> latest_;
};

}  // namespace alight::drone_app::ardrone2
