#pragma once

#include <optional>
#include <string>

// GPIO lines of the AR.Drone 2 main board. DevGpio drives them through Parrot's /dev/gpio
// driver (ioctls 'p' 0, 1, 2); the interface lets the motor and navboard start-up sequences run
// in tests against a recording fake.
namespace alight::drone_app::ardrone2 {

namespace pins {
inline constexpr int kMotorSelect1 = 171;  // 171-174: motors 1-4
inline constexpr int kMotorFaultReset = 175;
inline constexpr int kMotorFault = 176;
inline constexpr int kNavboardEnable = 177;
inline constexpr int kLedGreen = 180;
inline constexpr int kLedRed = 181;
}  // namespace pins

class GpioLines {
 public:
  virtual ~GpioLines() = default;
  virtual bool set_output(int pin, bool high) = 0;
  virtual bool set_input(int pin) = 0;
  virtual std::optional<bool> read(int pin) = 0;
};

class DevGpio final : public GpioLines {
 public:
  DevGpio() = default;
  DevGpio(const DevGpio&) = delete;
  DevGpio& operator=(const DevGpio&) = delete;
  ~DevGpio() override;
  std::string open(const std::string& path);  // empty on success

  bool set_output(int pin, bool high) override;
  bool set_input(int pin) override;
  std::optional<bool> read(int pin) override;

 private:
  int fd_ = -1;
};

}  // namespace alight::drone_app::ardrone2
