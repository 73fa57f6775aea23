// The AR.Drone 2 platform without the drone: byte formats from vectors built here by hand, and
// the device classes against pseudo-terminals standing in for the serial ports and a fake GPIO.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "../../integration/eventually.hpp"
#include "common/clock.hpp"
#include "common/config.hpp"
#include "drone_app/platform/ardrone2/ardrone2_params.hpp"
#include "drone_app/platform/ardrone2/battery_adc.hpp"
#include "drone_app/platform/ardrone2/imu_calibration.hpp"
#include "drone_app/platform/ardrone2/motor_board.hpp"
#include "drone_app/platform/ardrone2/motor_protocol.hpp"
#include "drone_app/platform/ardrone2/motor_safety.hpp"
#include "drone_app/platform/ardrone2/navboard.hpp"
#include "drone_app/platform/ardrone2/navboard_protocol.hpp"
#include "drone_app/platform/ardrone2/serial_port.hpp"

namespace {

using namespace alight::drone_app::ardrone2;
using namespace std::chrono_literals;
using alight::testing::eventually;

// ---- navboard frames -------------------------------------------------------------------------

void put16(std::vector<uint8_t>& b, size_t at, uint16_t v) {
  b[at] = v & 0xff;
  b[at + 1] = v >> 8;
}

// A navdata frame laid out by hand, field by field at its byte offsets, its checksum summed here.
std::vector<uint8_t> hand_frame(uint16_t seq, uint16_t us_echo = 0) {
  std::vector<uint8_t> b(60, 0);
  put16(b, 0x00, 0x3a);
  put16(b, 0x02, seq);
  put16(b, 0x04, 2048);  // acc x
  put16(b, 0x06, 2049);
  put16(b, 0x08, 2560);  // acc z: +1 g on the board's axis
  put16(b, 0x0a, 0xffff);  // gyro x = -1
  put16(b, 0x0c, 100);
  put16(b, 0x0e, static_cast<uint16_t>(-200));
  put16(b, 0x10, 0x1111);  // accelerometer temperature
  put16(b, 0x12, 0x2222);  // gyro temperature
  put16(b, 0x14, us_echo);
  put16(b, 0x24, 3);                 // nb_echo
  put16(b, 0x26, 0x5678);            // sum_echo low
  put16(b, 0x28, 0x0001);            // sum_echo high
  put16(b, 0x2a, static_cast<uint16_t>(-5));
  put16(b, 0x2c, 7);
  put16(b, 0x2e, 0x4321);            // pressure low
  put16(b, 0x30, 0x0002);            // pressure high
  put16(b, 0x32, 0x0333);
  put16(b, 0x34, static_cast<uint16_t>(-30));  // mag
  put16(b, 0x36, 40);
  put16(b, 0x38, 50);
  uint32_t sum = 0;
  for (size_t at = 2; at <= 56; at += 2) sum += b[at] | (b[at + 1] << 8);
  put16(b, 0x3a, static_cast<uint16_t>(sum));
  return b;
}

std::span<const uint8_t, 60> as60(const std::vector<uint8_t>& b) { return std::span<const uint8_t, 60>(b.data(), 60); }

TEST(Navboard, DecodesEveryFieldAtItsOffset) {
  const auto b = hand_frame(0x1234, 0x8000 | 1000);
  const auto f = decode_nav_frame(as60(b));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->seq, 0x1234);
  EXPECT_EQ(f->acc[0], 2048);
  EXPECT_EQ(f->acc[1], 2049);
  EXPECT_EQ(f->acc[2], 2560);
  EXPECT_EQ(f->gyro[0], -1);
  EXPECT_EQ(f->gyro[1], 100);
  EXPECT_EQ(f->gyro[2], -200);
  EXPECT_EQ(f->acc_temp, 0x1111);
  EXPECT_EQ(f->gyro_temp, 0x2222);
  EXPECT_EQ(f->nb_echo, 3);
  EXPECT_EQ(f->sum_echo, 0x00015678u);
  EXPECT_EQ(f->gradient, -5);
  EXPECT_EQ(f->flag_echo_ini, 7);
  EXPECT_EQ(f->pressure, 0x00024321);
  EXPECT_EQ(f->pressure_temp, 0x0333);
  EXPECT_EQ(f->mag[0], -30);
  EXPECT_EQ(f->mag[1], 40);
  EXPECT_EQ(f->mag[2], 50);
  std::array<uint8_t, 60> same{};
  std::copy(b.begin(), b.end(), same.begin());
  EXPECT_EQ(encode_nav_frame(*f), same);
}

TEST(Navboard, RejectsABadChecksumOrSizeWord) {
  auto b = hand_frame(1);
  b[0x0c] ^= 0x01;  // one bit of the gyro
  EXPECT_FALSE(decode_nav_frame(as60(b)));
  auto c = hand_frame(1);
  c[0] = 0x3b;
  EXPECT_FALSE(decode_nav_frame(as60(c)));
  auto d = hand_frame(1);
  d[0x3a] ^= 0x80;  // the checksum itself
  EXPECT_FALSE(decode_nav_frame(as60(d)));
}

TEST(Navboard, SonarHeightOnlyWithANewEcho) {
  EXPECT_FALSE(sonar_height_m(1000));
  ASSERT_TRUE(sonar_height_m(0x8000 | 1000));
  EXPECT_NEAR(*sonar_height_m(0x8000 | 1000), 0.34, 1e-12);
}

TEST(NavStream, ReassemblesFramesFromReadsOfAnySize) {
  std::vector<uint8_t> bytes;
  for (uint16_t s = 0; s < 5; ++s) {
    const auto f = hand_frame(s);
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  for (const size_t chunk : {1, 7, 59, 60, 61, 300}) {
    NavStream stream;
    std::vector<NavFrame> out;
    for (size_t at = 0; at < bytes.size(); at += chunk) {
      stream.feed(std::span<const uint8_t>(bytes).subspan(at, std::min(chunk, bytes.size() - at)), out);
    }
    ASSERT_EQ(out.size(), 5u) << "chunk " << chunk;
    for (uint16_t s = 0; s < 5; ++s) EXPECT_EQ(out[s].seq, s);
    EXPECT_EQ(stream.stats().checksum_errors, 0u);
    EXPECT_EQ(stream.stats().bytes_skipped, 0u);
  }
}

TEST(NavStream, ResynchronisesAfterGarbageAndACorruptFrame) {
  std::vector<uint8_t> bytes = {0x00, 0x3a, 0x00, 0x99, 0x3a};  // noise with false syncs
  const auto a = hand_frame(10), bad = hand_frame(11), c = hand_frame(12);
  bytes.insert(bytes.end(), a.begin(), a.end());
  auto corrupt = bad;
  corrupt[20] ^= 0xff;
  bytes.insert(bytes.end(), corrupt.begin(), corrupt.end());
  bytes.insert(bytes.end(), c.begin(), c.end());
  // A frame cut short (a lost byte) followed by a whole one.
  auto d = hand_frame(13), e = hand_frame(14);
  d.erase(d.begin() + 30);
  bytes.insert(bytes.end(), d.begin(), d.end());
  bytes.insert(bytes.end(), e.begin(), e.end());
  NavStream stream;
  std::vector<NavFrame> out;
  stream.feed(bytes, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].seq, 10);
  EXPECT_EQ(out[1].seq, 12);
  EXPECT_EQ(out[2].seq, 14);
  EXPECT_GE(stream.stats().checksum_errors, 2u);  // the corrupt one, the short one
  EXPECT_EQ(stream.stats().frames, 3u);
  EXPECT_GT(stream.stats().bytes_skipped, 5u);
}

// ---- IMU calibration and scaling -------------------------------------------------------------

NavFrame still_frame(std::mt19937& rng, double gyro_noise, Eigen::Vector3d gyro_bias, double tilt_rad = 0,
                     double accel_noise = 1.0) {
  std::normal_distribution<double> n(0, 1);
  NavFrame f;
  // Board axes from body axes with Paparazzi's signs: accel x -, y +, z +; gyro +, -, -.
  const Eigen::Vector3d f_body_g(-std::sin(tilt_rad), 0, -std::cos(tilt_rad));  // specific force, g
  const Eigen::Vector3d sign(-1, 1, 1);
  const Eigen::Vector3d raw = Eigen::Vector3d::Constant(2048) + sign.cwiseProduct(f_body_g) * 512 + Eigen::Vector3d(7, -4, 3);
  for (int i = 0; i < 3; ++i) {
    f.acc[i] = static_cast<uint16_t>(std::lround(raw[i] + accel_noise * n(rng)));
    f.gyro[i] = static_cast<int16_t>(std::lround(gyro_bias[i] + gyro_noise * n(rng)));
  }
  return f;
}

TEST(ImuCalibration, StillAndLevelGivesGravityDownAndNoRotation) {
  std::mt19937 rng(1);
  ImuCalibrator cal(ImuScaling{}, CalibrationParams{});
  const Eigen::Vector3d bias(12, -30, 5);
  while (!cal.full()) cal.add(still_frame(rng, 2.0, bias));
  std::string why;
  const auto c = cal.finish(why);
  ASSERT_TRUE(c) << why;
  EXPECT_NEAR(c->gyro_bias_raw.x(), 12, 0.5);
  EXPECT_NEAR(c->gyro_bias_raw.y(), -30, 0.5);
  const auto s = to_imu_sample(still_frame(rng, 0, bias, 0, 0), ImuScaling{}, *c, 42);
  EXPECT_EQ(s.time_ns, 42);
  EXPECT_NEAR(s.gyro.norm(), 0, 0.002);
  EXPECT_NEAR(s.accel.x(), 0, 0.05);
  EXPECT_NEAR(s.accel.y(), 0, 0.05);
  EXPECT_NEAR(s.accel.z(), -9.81, 0.05);
}

TEST(ImuCalibration, AppliesTheBoardToBodySigns) {
  ImuCalibration c;  // no bias, nominal scale
  NavFrame f;
  f.acc = {2048, 2048, 2048};
  f.gyro = {164, 164, 164};  // 10 deg/s about each board axis
  const auto s = to_imu_sample(f, ImuScaling{}, c, 0);
  const double r = 10 * M_PI / 180;
  EXPECT_NEAR(s.gyro.x(), r, 1e-9);
  EXPECT_NEAR(s.gyro.y(), -r, 1e-9);
  EXPECT_NEAR(s.gyro.z(), -r, 1e-9);
  f.acc = {2048 + 512, 2048, 2048};  // +1 g on board x is -1 g on body x
  EXPECT_NEAR(to_imu_sample(f, ImuScaling{}, c, 0).accel.x(), -9.81, 1e-9);
}

TEST(ImuCalibration, RefusesAMovingTiltedOrShortCollection) {
  std::mt19937 rng(2);
  std::string why;
  {
    ImuCalibrator cal(ImuScaling{}, CalibrationParams{});
    while (!cal.full()) cal.add(still_frame(rng, 40.0, Eigen::Vector3d::Zero()));  // 2.4 deg/s of noise
    EXPECT_FALSE(cal.finish(why));
    EXPECT_NE(why.find("moved"), std::string::npos) << why;
  }
  {
    ImuCalibrator cal(ImuScaling{}, CalibrationParams{});
    while (!cal.full()) cal.add(still_frame(rng, 1.0, Eigen::Vector3d::Zero(), 0.3));
    EXPECT_FALSE(cal.finish(why));
    EXPECT_NE(why.find("not level"), std::string::npos) << why;
  }
  {
    ImuCalibrator cal(ImuScaling{}, CalibrationParams{});
    for (int i = 0; i < 10; ++i) cal.add(still_frame(rng, 1.0, Eigen::Vector3d::Zero()));
    EXPECT_FALSE(cal.finish(why));
    EXPECT_NE(why.find("only 10"), std::string::npos) << why;
    EXPECT_FALSE(cal.full());  // finish() started a new collection
  }
}

// ---- motors ---------------------------------------------------------------------------------

TEST(MotorProtocol, PacksFourNineBitSpeedsAsTheBoardExpects) {
  // 001 000000001 000000010 000000011 000000100 0, written out by hand.
  const std::string bits = std::string("001") + "000000001" + "000000010" + "000000011" + "000000100" + "0";
  std::array<uint8_t, 5> want{};
  for (int i = 0; i < 40; ++i) want[i / 8] |= (bits[i] == '1') << (7 - i % 8);
  EXPECT_EQ(encode_speed_frame({1, 2, 3, 4}), want);
  EXPECT_EQ(encode_speed_frame({0, 0, 0, 0}), (std::array<uint8_t, 5>{0x20, 0, 0, 0, 0}));
  EXPECT_EQ(encode_speed_frame({511, 511, 511, 511}), (std::array<uint8_t, 5>{0x3f, 0xff, 0xff, 0xff, 0xfe}));
  EXPECT_EQ(encode_speed_frame({600, 0, 0, 0}), encode_speed_frame({511, 0, 0, 0}));  // clamped
  const auto back = decode_speed_frame(encode_speed_frame({300, 7, 511, 128}));
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, (std::array<uint16_t, 4>{300, 7, 511, 128}));
  EXPECT_FALSE(decode_speed_frame({0x60, 0, 0, 0, 0}));  // header 011
  EXPECT_FALSE(decode_speed_frame({0x20, 0, 0, 0, 1}));  // trailing bit set
}

TEST(MotorProtocol, ThrustCurve) {
  const ThrustCurve c{1.6, 20};
  EXPECT_EQ(pwm_from_thrust(0, c), 0);
  EXPECT_EQ(pwm_from_thrust(-1, c), 0);
  EXPECT_EQ(pwm_from_thrust(NAN, c), 0);
  EXPECT_EQ(pwm_from_thrust(1.6, c), 511);
  EXPECT_EQ(pwm_from_thrust(5.0, c), 511);
  EXPECT_EQ(pwm_from_thrust(0.4, c), 256);  // a quarter of the thrust: half the PWM
  EXPECT_EQ(pwm_from_thrust(1e-6, c), 20);  // never below the stall speed while asked to spin
}

TEST(MotorSafety, ArmingAndTheWatchdogRules) {
  MotorSafety s(MotorSafetyParams{0.05});
  MotorSafetyInputs in;
  in.now_ns = 1'000'000'000;
  in.last_command_ns = in.now_ns;
  EXPECT_EQ(s.arm_refusal(in), "the IMU is not calibrated");
  in.imu_calibrated = true;
  EXPECT_EQ(s.arm_refusal(in), "");
  in.fault_line = true;
  EXPECT_NE(s.arm_refusal(in), "");
  EXPECT_NE(s.stop_reason(in), "");
  in.fault_line = false;
  in.now_ns += 40'000'000;
  EXPECT_EQ(s.stop_reason(in), "");
  in.now_ns += 20'000'000;
  EXPECT_EQ(s.stop_reason(in), "the control loop missed its deadline");
}

// ---- battery ------------------------------------------------------------------------

TEST(BatteryAdc, CountsAndVolts) {
  EXPECT_EQ(madc_counts(0xc0, 0xff), 1023);
  EXPECT_EQ(madc_counts(0x40, 0xb8), 737);  // 0xb8 << 2 | 1
  EXPECT_NEAR(battery_volts(737), 10.02, 0.01);  // Paparazzi's bench point: 10.0 V read 737
  EXPECT_NEAR(battery_volts(886), 12.05, 0.01);
  EXPECT_DOUBLE_EQ(battery_fraction(11.0, 9.6, 12.4), 0.5);
  EXPECT_DOUBLE_EQ(battery_fraction(8.0, 9.6, 12.4), 0.0);
  EXPECT_DOUBLE_EQ(battery_fraction(13.0, 9.6, 12.4), 1.0);
}

// ---- the devices over pseudo-terminals ------------------------------------------------------

struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master >= 0 && grantpt(master) == 0 && unlockpt(master) == 0) slave = ptsname(master);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
  }
  void write(std::span<const uint8_t> b) const { ASSERT_EQ(::write(master, b.data(), b.size()), static_cast<ssize_t>(b.size())); }
  // Up to n bytes within timeout_ms.
  std::vector<uint8_t> read(size_t n, int timeout_ms) const {
    std::vector<uint8_t> out;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (out.size() < n && std::chrono::steady_clock::now() < deadline) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      uint8_t buf[4096];  // a reader that keeps up: a full terminal makes the board's writes fail
      const ssize_t r = ::read(master, buf, std::min(sizeof buf, n - out.size()));
      if (r > 0) out.insert(out.end(), buf, buf + r);
    }
    return out;
  }
};

// A port that fills (the other end not reading) takes part of a 5-byte message and then no
// more: the line must still carry whole messages in order once it drains, the cut message's
// tail first. Before, the tail was dropped and the next message's bytes followed the cut one's.
TEST(SerialPort, AMessageCutByAFullPortIsFinishedBeforeTheNext) {
  auto message = [](uint32_t k) {
    return std::array<uint8_t, 5>{0x20, static_cast<uint8_t>(k), static_cast<uint8_t>(k >> 8),
                                  static_cast<uint8_t>(k >> 16), 0x5a};
  };
  // A full port cuts a message only where its room is not a whole number of them: of five
  // terminals, each given 0 to 4 bytes first, one cuts the last message it takes.
  for (size_t lead = 0; lead < 5; ++lead) {
    Pty pty;
    ASSERT_FALSE(pty.slave.empty());
    SerialPort port;
    ASSERT_EQ(port.open(pty.slave, 115200), "");
    const std::vector<uint8_t> first(lead, 0x11);
    if (lead > 0) {
      ASSERT_TRUE(port.write_all(first));
    }
    uint32_t sent = 0;
    // Until the terminal is full: some 20 kB.
    while (sent < 200'000 && port.write_all(message(sent))) ++sent;
    ASSERT_LT(sent, 200'000u) << "the terminal never filled";
    if (port.unsent() == 0) continue;  // it filled on a message's end: the next lead
    // Still full: the next message is not started.
    EXPECT_FALSE(port.write_all(message(sent + 1)));
    std::vector<uint8_t> line;
    for (auto b = pty.read(1 << 20, 200); !b.empty(); b = pty.read(1 << 20, 100))
      line.insert(line.end(), b.begin(), b.end());
    ASSERT_NE((line.size() - lead) % 5, 0u)
        << "the line ends on a message's end, yet a tail is kept";
    EXPECT_TRUE(port.write_all(message(sent + 2)));
    EXPECT_EQ(port.unsent(), 0u);
    for (auto b = pty.read(1 << 20, 200); !b.empty(); b = pty.read(1 << 20, 100))
      line.insert(line.end(), b.begin(), b.end());
    ASSERT_EQ((line.size() - lead) % 5, 0u) << "a message cut short on the line";
    std::vector<uint8_t> want = first;
    for (uint32_t k = 0; k <= sent; ++k) {
      const auto m = message(k);
      want.insert(want.end(), m.begin(), m.end());
    }
    const auto last = message(sent + 2);
    want.insert(want.end(), last.begin(), last.end());
    EXPECT_TRUE(line == want) << line.size() << " bytes on the line, " << want.size()
                              << " expected";
    return;
  }
  FAIL() << "no full terminal left the tail of a message cut short to be finished";
}

struct FakeGpio final : GpioLines {
  std::mutex mu;
  std::map<int, int> level;  // -1 input
  bool fault = false;
  bool set_output(int pin, bool high) override {
    std::lock_guard l(mu);
    level[pin] = high;
    return true;
  }
  bool set_input(int pin) override {
    std::lock_guard l(mu);
    level[pin] = -1;
    return true;
  }
  std::optional<bool> read(int pin) override {
    std::lock_guard l(mu);
    if (pin == pins::kMotorFault) return fault;
    return level[pin] == 1;
  }
  int get(int pin) {
    std::lock_guard l(mu);
    return level.count(pin) ? level[pin] : -2;
  }
};

struct FakeImu final : alight::drone_app::hal::Imu {
  std::atomic<bool> ok{true};
  std::optional<alight::drone_app::hal::ImuSample> latest() override { return std::nullopt; }
  bool calibrated() const override { return ok; }
};

// The four controllers on one bus: each answers the init command only while its select line
// (active low, as by default) picks it alone, then takes its id; then five multicast bytes.
void run_controllers(const Pty& pty, FakeGpio& gpio, std::atomic<int>& answered) {
  for (int m = 0; m < 4; ++m) {
    const auto cmd = pty.read(1, 2000);
    if (cmd != std::vector<uint8_t>{kMotorCmdInit}) return;
    int selected = 0;
    for (int k = 0; k < 4; ++k) selected += gpio.get(pins::kMotorSelect1 + k) == 0;
    if (selected != 1 || gpio.get(pins::kMotorSelect1 + m) != 0) return;  // silence: the init times out
    pty.write(std::vector<uint8_t>(kMotorInitReply.begin(), kMotorInitReply.end()));
    if (pty.read(1, 2000) != std::vector<uint8_t>{static_cast<uint8_t>(m + 1)}) return;
    ++answered;
  }
  if (pty.read(5, 2000) == std::vector<uint8_t>(5, kMotorCmdMulticast)) ++answered;
}

TEST(MotorBoard, BringsUpEachControllerArmsOnlyWhenSafeAndStopsOnASilentLoop) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  FakeGpio gpio;
  FakeImu imu;
  imu.ok = false;
  alight::common::SteadyClock clock;
  MotorBoardParams p;
  p.device = pty.slave;
  p.safety.command_timeout_s = 0.1;
  MotorBoard motors(p, clock, gpio, imu);
  std::atomic<int> answered{0};
  std::thread controllers([&] { run_controllers(pty, gpio, answered); });
  const auto why = motors.init();
  controllers.join();
  ASSERT_EQ(why, "");
  EXPECT_EQ(answered, 5);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(gpio.get(pins::kMotorSelect1 + k), 0) << "every motor hears the speed frames";
  EXPECT_EQ(pty.read(5, 1000), std::vector<uint8_t>({0x20, 0, 0, 0, 0}));  // init ends with a stop frame

  // Not calibrated: refused, and latched as a fault the mission sees.
  EXPECT_FALSE(motors.arm());
  EXPECT_TRUE(motors.fault());
  EXPECT_NE(motors.fault_reason().find("not calibrated"), std::string::npos);

  MotorBoard again(p, clock, gpio, imu);
  std::thread controllers2([&] { run_controllers(pty, gpio, answered); });
  ASSERT_EQ(again.init(), "");
  controllers2.join();
  pty.read(5, 1000);
  imu.ok = true;
  ASSERT_TRUE(again.arm());
  EXPECT_EQ(gpio.get(pins::kLedGreen), 1);
  again.command({1.75, 0.4375, 0, 1.75});
  const auto frame = pty.read(5, 1000);
  ASSERT_EQ(frame.size(), 5u);
  const auto pwm = decode_speed_frame({frame[0], frame[1], frame[2], frame[3], frame[4]});
  ASSERT_TRUE(pwm);
  EXPECT_EQ(*pwm, (std::array<uint16_t, 4>{511, 256, 0, 511}));
  // The loop goes quiet: the watchdog stops the motors and latches why.
  ASSERT_TRUE(eventually([&] { return again.fault(); }, 2000ms));
  EXPECT_FALSE(again.armed());
  EXPECT_EQ(again.fault_reason(), "the control loop missed its deadline");
  EXPECT_EQ(gpio.get(pins::kLedRed), 1);
  EXPECT_EQ(pty.read(5, 1000), std::vector<uint8_t>({0x20, 0, 0, 0, 0}));
  EXPECT_FALSE(again.arm()) << "a latched stop holds until the next init";
}

// A motor board brought up on a pseudo-terminal of four fake controllers, the stop frame that
// ends its init read.
struct BoardOnPty {
  Pty pty;
  FakeGpio gpio;
  FakeImu imu;
  alight::common::SteadyClock clock;
  std::unique_ptr<MotorBoard> motors;
  std::string init_error = "no pseudo-terminal";
  explicit BoardOnPty(double command_timeout_s = MotorSafetyParams{}.command_timeout_s) {
    if (pty.slave.empty()) return;
    MotorBoardParams p;
    p.device = pty.slave;
    p.safety.command_timeout_s = command_timeout_s;
    motors = std::make_unique<MotorBoard>(p, clock, gpio, imu);
    std::atomic<int> answered{0};
    std::thread controllers([&] { run_controllers(pty, gpio, answered); });
    init_error = motors->init();
    controllers.join();
    pty.read(5, 1000);
  }
};

// The kill path disarms from the link's thread while the loop may be half-way through a command:
// whatever the interleaving, nothing but stop frames may follow the stop until the next arm.
// Between each disarm and the re-arm the test writes a marker into the same line, so the
// stream shows what the board wrote in that interval. 3000 stops under a loop that commands
// without pause: a command that skips the armed check fails every time; the narrow window of
// a check made outside the write lock (the bug this guards) shows only now and then. The
// watchdog's deadline is 5 s here, not 50 ms: this is not its test, and under QEMU on a loaded
// machine the commanding thread can be off the CPU for longer than 50 ms.
TEST(MotorBoard, NoSpeedFrameIsWrittenBetweenADisarmFromAnotherThreadAndTheNextArm) {
  BoardOnPty board(5.0);
  ASSERT_EQ(board.init_error, "");
  auto& pty = board.pty;
  auto& motors = *board.motors;
  const int marker_fd = ::open(pty.slave.c_str(), O_WRONLY | O_NOCTTY);
  ASSERT_GE(marker_fd, 0);
  const std::array<uint8_t, 5> marker{0xff, 0xff, 0xff, 0xff, 0xff};
  std::atomic<bool> reading{true}, commanding{true};
  std::vector<uint8_t> bytes;
  std::thread reader([&] {
    while (reading) {
      const auto b = pty.read(4096, 5);
      bytes.insert(bytes.end(), b.begin(), b.end());
    }
  });
  ASSERT_TRUE(motors.arm());
  std::thread loop([&] {
    while (commanding) motors.command({1.0, 1.0, 1.0, 1.0});
  });
  constexpr int kRounds = 3000;
  int rounds = 0;  // the threads are joined before any assertion ends the test
  bool written = true, armed = true;
  for (; rounds < kRounds && written && armed; ++rounds) {
    std::this_thread::sleep_for(std::chrono::microseconds(20));
    motors.disarm();
    written = ::write(marker_fd, marker.data(), marker.size()) == 5;
    armed = motors.arm();
  }
  commanding = false;
  loop.join();
  motors.disarm();
  reading = false;
  reader.join();
  // Every write is done: what the reader had not read yet is still in the terminal.
  for (auto b = pty.read(4096, 100); !b.empty(); b = pty.read(4096, 100))
    bytes.insert(bytes.end(), b.begin(), b.end());
  ::close(marker_fd);
  ASSERT_TRUE(written) << "round " << rounds;
  ASSERT_TRUE(armed) << "round " << rounds << ": " << motors.fault_reason();
  ASSERT_EQ(bytes.size() % 5, 0u);
  const std::vector<uint8_t> stop{0x20, 0, 0, 0, 0};
  int markers = 0, speed_after_stop = 0;
  bool stopped = false;
  for (size_t i = 0; i < bytes.size(); i += 5) {
    const std::vector<uint8_t> f(bytes.begin() + i, bytes.begin() + i + 5);
    if (f == std::vector<uint8_t>(marker.begin(), marker.end())) {
      ++markers;
      stopped = false;
    } else if (f == stop) {
      stopped = true;
    } else if (stopped) {
      ++speed_after_stop;
    }
  }
  EXPECT_EQ(markers, kRounds);
  EXPECT_EQ(speed_after_stop, 0) << "speed frames written after a disarm had returned";
}

// The operator's kill: a disarm that no arm undoes in this run.
TEST(MotorBoard, AKilledBoardStopsAndNeverArmsAgain) {
  BoardOnPty board;
  ASSERT_EQ(board.init_error, "");
  auto& pty = board.pty;
  auto& motors = *board.motors;
  ASSERT_TRUE(motors.arm());
  motors.command({1.0, 1.0, 1.0, 1.0});
  ASSERT_EQ(pty.read(5, 1000).size(), 5u);
  motors.kill();
  EXPECT_EQ(pty.read(5, 1000), std::vector<uint8_t>({0x20, 0, 0, 0, 0}));
  EXPECT_FALSE(motors.armed());
  EXPECT_FALSE(motors.arm());
  motors.command({1.0, 1.0, 1.0, 1.0});
  EXPECT_TRUE(pty.read(5, 100).empty()) << "a killed board wrote a speed frame";
  EXPECT_FALSE(motors.fault()) << "a kill is the operator's, not a fault of the board";
}

TEST(MotorBoard, SaysWhichMotorDidNotAnswer) {
  Pty pty;
  FakeGpio gpio;
  FakeImu imu;
  alight::common::SteadyClock clock;
  MotorBoardParams p;
  p.device = pty.slave;
  p.select_active_high = true;  // the wrong polarity for these controllers: nobody answers
  p.reply_timeout_ms = 50;
  MotorBoard motors(p, clock, gpio, imu);
  std::atomic<int> answered{0};
  std::thread controllers([&] { run_controllers(pty, gpio, answered); });
  const auto why = motors.init();
  controllers.join();
  EXPECT_NE(why.find("motor 1 did not answer"), std::string::npos) << why;
  EXPECT_NE(why.find("motor_select_active_high"), std::string::npos) << why;

  MotorBoardParams missing;
  missing.device = "/nonexistent/ttyO0";
  MotorBoard none(missing, clock, gpio, imu);
  EXPECT_NE(none.init().find("/nonexistent/ttyO0"), std::string::npos);
  EXPECT_FALSE(none.arm());
}

TEST(NavboardDevice, CalibratesThenStreamsSamplesAndSurvivesNoise) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty());
  FakeGpio gpio;
  alight::common::SteadyClock clock;
  NavboardParams p;
  p.device = pty.slave;
  p.calibration.samples = 100;
  p.calibration_timeout_s = 5;
  Navboard nav(p, clock, gpio);
  ASSERT_EQ(nav.start(), "");
  EXPECT_EQ(gpio.get(pins::kNavboardEnable), 1);
  EXPECT_EQ(pty.read(2, 1000), std::vector<uint8_t>({kNavCmdStop, kNavCmdStart}));
  EXPECT_FALSE(nav.imu().calibrated());

  std::atomic<bool> feeding{true};
  std::thread board([&] {
    std::mt19937 rng(3);
    uint16_t seq = 0;
    while (feeding) {
      auto f = still_frame(rng, 2.0, Eigen::Vector3d(20, 0, -8));
      f.seq = seq++;
      f.us_echo = 0x8000 | 2000;  // 0.68 m
      const auto b = encode_nav_frame(f);
      // Every 50th frame arrives with a byte flipped, and some reads split frames.
      auto bytes = std::vector<uint8_t>(b.begin(), b.end());
      if (seq % 50 == 0) bytes[17] ^= 0x40;
      pty.write(std::span(bytes).first(23));
      pty.write(std::span(bytes).subspan(23));
      std::this_thread::sleep_for(5ms);
    }
  });
  const auto why = nav.calibrate();
  EXPECT_EQ(why, "");
  EXPECT_TRUE(nav.imu().calibrated());
  ASSERT_TRUE(eventually([&] { return nav.imu().latest().has_value(); }));
  const auto s = nav.imu().latest();
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->accel.z(), -9.81, 0.2);
  EXPECT_LT(s->gyro.norm(), 0.05);
  const auto h = nav.altimeter().latest();
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->height_m, 0.68, 1e-9);
  ASSERT_TRUE(eventually([&] { return nav.stats().stream.checksum_errors >= 1; }, 3000ms));
  feeding = false;
  board.join();
  // The board goes quiet: samples stop being offered once stale.
  EXPECT_TRUE(eventually([&] { return !nav.imu().latest().has_value(); }, 1000ms));
  const auto st = nav.stats();
  EXPECT_GT(st.stream.frames, 100u);
  EXPECT_EQ(st.calibration_attempts, 1u);
  nav.stop();
}

TEST(NavboardDevice, CalibrationTimesOutWithTheReasonWhenNothingArrives) {
  Pty pty;
  FakeGpio gpio;
  alight::common::SteadyClock clock;
  NavboardParams p;
  p.device = pty.slave;
  p.calibration_timeout_s = 1.0;
  Navboard nav(p, clock, gpio);
  ASSERT_EQ(nav.start(), "");
  const auto why = nav.calibrate();
  EXPECT_NE(why.find("no navdata frames arrived"), std::string::npos) << why;
  EXPECT_FALSE(nav.imu().calibrated());

  NavboardParams missing;
  missing.device = "/nonexistent/ttyO1";
  Navboard none(missing, clock, gpio);
  EXPECT_NE(none.start().find("/nonexistent/ttyO1"), std::string::npos);
}

TEST(Ardrone2Params, DefaultsAndErrorsNameTheKey) {
  auto cfg = alight::common::Config::from_string("ardrone2:\n  command_timeout_s: 0.08\n", "test.yaml");
  const auto flat = cfg.get(ardrone2_param_table());
  const auto c = to_config(flat, 1.6);
  EXPECT_DOUBLE_EQ(c.motors.safety.command_timeout_s, 0.08);
  EXPECT_DOUBLE_EQ(c.motors.curve.max_thrust_n, 1.6);
  EXPECT_EQ(c.navboard.device, "/dev/ttyO1");
  EXPECT_EQ(c.camera.device, "/dev/video2");
  for (const char* bad : {"ardrone2:\n  gyro_sign: [1, 0, -1]\n", "ardrone2:\n  battery_full_v: 9.0\n",
                          "ardrone2:\n  command_timeout_s: 5\n"}) {
    auto b = alight::common::Config::from_string(bad, "bad.yaml");
    try {
      b.get(ardrone2_param_table());
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const alight::common::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("ardrone2."), std::string::npos) << e.what();
    }
  }
}

}  // namespace
