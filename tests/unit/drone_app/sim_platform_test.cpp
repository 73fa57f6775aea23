// The sim platform's pure parts: the in-process mocap (the VRPN client's own decoding, the
// mocap axes and the latency), the flight report's figures against hand-made flights, the
// sim clock, the simulated devices that a paced run's FlightRunner flies on, and the mission
// section's checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <thread>

#include "../python_reads.hpp"
#include "common/config.hpp"
#include "drone_app/mission_params.hpp"
#include "drone_app/platform/sim/flight_report.hpp"
#include "drone_app/platform/sim/in_process_mocap.hpp"
#include "drone_app/platform/sim/sim_devices.hpp"
#include "drone_app/platform/sim/sim_flight.hpp"

namespace alight::drone_app::sim_platform {
namespace {

namespace vrpn = protocol::vrpn;

TEST(InProcessMocap, PosesComeBackInWorldAfterTheLatencyWithAVelocity) {
  const auto axes = *vrpn::axis_preset("y_up");
  InProcessMocap m({{"drone", 0}, {"ugv", 0}}, axes, 0.02, 0.005, 1.0);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  for (int i = 0; i <= 120; ++i) {
    const double t = i / 120.0;
    m.push(0, {t, Eigen::Vector3d(0.3 * t, -1, -1.5), q});
    m.deliver(t);  // before the latency has passed: nothing new
    if (i == 0) {
      EXPECT_FALSE(m.latest(0).has_value());
    }
  }
  m.deliver(1.0 + 0.005);
  const auto p = m.latest(0);
  ASSERT_TRUE(p);
  EXPECT_LT((p->p_world - Eigen::Vector3d(0.3, -1, -1.5)).norm(), 1e-5);  // through the wire's floats
  EXPECT_LT(p->q_world_body.angularDistance(q), 1e-5);
  EXPECT_EQ(p->receive_time_ns, std::llround((1.0 + 0.005 + 1.0) * 1e9));
  ASSERT_TRUE(p->velocity_valid);
  EXPECT_NEAR(p->v_world.x(), 0.3, 0.01);
  EXPECT_FALSE(m.latest(1).has_value());  // the other body never reported
}

// A latency that scatters: 8 ms give or take 2, as a lab's mocap network delivers, never out
// of order.
TEST(InProcessMocap, ALatencyWithJitterScattersAboutItsMeanAndKeepsTheOrder) {
  const auto axes = *vrpn::axis_preset("y_up");
  InProcessMocap m({{"drone", 0}}, axes, 0.02, 0.008, 1.0, 0.002, 7);
  std::vector<double> delay;
  double last_x = -1;
  constexpr int kSamples = 2000;
  for (int tick = 0; tick <= kSamples * 100 + 1000; ++tick) {
    // Samples at 120 Hz, delivered on a 1/12 ms tick.
    const double t = tick / 12000.0;
    if (tick % 100 == 0 && tick / 100 < kSamples)
      m.push(0, {t, Eigen::Vector3d(tick / 100, 0, 0), Eigen::Quaterniond::Identity()});
    m.deliver(t);
    const auto& p = m.latest(0);
    if (!p || p->p_world.x() == last_x) continue;
    ASSERT_GT(p->p_world.x(), last_x) << "delivered out of order";
    last_x = p->p_world.x();
    delay.push_back(t - std::lround(last_x) / 120.0);
  }
  ASSERT_GT(delay.size(), kSamples * 9 / 10);
  const double mean =
      std::accumulate(delay.begin(), delay.end(), 0.0) / static_cast<double>(delay.size());
  double var = 0;
  for (double d : delay) var += (d - mean) * (d - mean);
  EXPECT_NEAR(mean, 0.008, 0.0003);
  EXPECT_NEAR(std::sqrt(var / static_cast<double>(delay.size())), 0.002, 0.0003);
  EXPECT_GE(*std::min_element(delay.begin(), delay.end()), 0);
}

TEST(SimClock, RunsAtItsSpeedFromItsAnchor) {
  SimClock c;
  c.anchor(SimClock::at(10.0), 4.0);
  const auto t0 = c.now();
  c.sleep_until(t0 + common::from_seconds(0.2));  // 50 ms of wall time
  const double elapsed = common::to_seconds(c.now() - t0);
  EXPECT_GE(elapsed, 0.2);
  EXPECT_NEAR(SimClock::seconds(t0), 10.0, 0.05);
  EXPECT_DOUBLE_EQ(SimClock::seconds(SimClock::at(3.25)), 3.25);
}

// Bounded by the world, the clock is never ahead of it: a sleeper wakes once the world has
// reached its deadline, however far the wall has gone; released, it follows the wall again.
TEST(SimClock, BoundedByTheWorldNeitherReadsNorWakesAheadOfIt) {
  SimClock c;
  c.anchor(SimClock::at(0), 4.0);
  c.world_at(SimClock::at(0.01));
  const auto deadline = SimClock::at(0.02);
  std::atomic<bool> woke{false};
  std::thread sleeper([&] {
    c.sleep_until(deadline);
    woke = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // 120 ms of the wall's sim time
  EXPECT_EQ(c.now(), SimClock::at(0.01));
  EXPECT_GT(c.paced(), SimClock::at(0.1));
  EXPECT_FALSE(woke);
  c.world_at(SimClock::at(0.015));
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(woke);
  c.world_at(SimClock::at(0.02));
  sleeper.join();
  EXPECT_TRUE(woke);
  // The world stopped: a sleeper past its last time wakes by the wall alone.
  c.release();
  const auto later = c.now() + common::from_seconds(0.04);
  c.sleep_until(later);
  EXPECT_GE(c.now(), later);
}

// The devices keep hal's contracts as the drone's drivers do.
TEST(SimDevices, MotorsIgnoreCommandsWhileDisarmedAndStayDeadAfterAKill) {
  SimMotors m;
  m.command({1, 1, 1, 1});
  EXPECT_EQ(m.thrust(), (std::array<double, 4>{}));
  ASSERT_TRUE(m.arm());
  m.command({1, 2, 3, 4});
  EXPECT_EQ(m.thrust(), (std::array<double, 4>{1, 2, 3, 4}));
  EXPECT_TRUE(m.armed());
  m.disarm();
  EXPECT_EQ(m.thrust(), (std::array<double, 4>{}));
  ASSERT_TRUE(m.arm());
  m.command({1, 2, 3, 4});
  m.kill();
  EXPECT_FALSE(m.armed());
  EXPECT_EQ(m.thrust(), (std::array<double, 4>{}));
  EXPECT_FALSE(m.arm());
  m.command({1, 1, 1, 1});
  EXPECT_EQ(m.thrust(), (std::array<double, 4>{}));
}

TEST(SimDevices, TheImuGivesEachSampleOnceAndTheSonarKeepsItsLast) {
  SimImu imu;
  EXPECT_FALSE(imu.latest());
  imu.put({1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  imu.put({2, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  const auto s = imu.latest();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->time_ns, 2);
  EXPECT_FALSE(imu.latest());
  SimAltimeter sonar;
  sonar.put({5, 0.7});
  EXPECT_DOUBLE_EQ(sonar.latest()->height_m, 0.7);
  EXPECT_DOUBLE_EQ(sonar.latest()->height_m, 0.7);
}

TEST(SimDevices, TheCameraHandsOverItsNewestFrameAndClosingWakesItsReader) {
  SimCamera cam;
  cam.put({1, 7, 2, 1, {0, 0}});
  cam.put({2, 8, 2, 1, {0, 0}});
  const auto f = cam.next_frame();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->frame_seq, 8u);
  std::optional<hal::CameraImage> got = hal::CameraImage{};
  std::thread reader([&] { got = cam.next_frame(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  cam.close();
  reader.join();
  EXPECT_FALSE(got);
}

// A flight of 10 s: the target drives along x at 0.1 m/s; the drone lands at 8 s, 2 cm behind.
FlightReport made_up_flight() {
  FlightReport r;
  r.set_scenario("made_up", 5);
  r.set_start(1.0);
  for (int i = 0; i <= 500; ++i) {
    FlightRow row;
    row.t = i * 0.02;
    row.target = Eigen::Vector4d(0.1 * row.t, 0, -0.2, 0);
    row.state = row.t < 3 ? mission::State::kHover : (row.t < 8 ? mission::State::kDescend : mission::State::kLanded);
    r.add_row(row);
  }
  for (int k = 0; k < 300; ++k) {
    AnswerRow a;
    a.seq = static_cast<uint32_t>(k);
    a.t_capture = 2 + k / 60.0;
    a.state = a.t_capture < 3 ? mission::State::kHover : mission::State::kDescend;
    a.answer.detected = k % 10 != 0;  // 90 % detected
    a.answer.filter_valid = true;
    a.answer.prediction_horizon_s = 0.1;
    // Measured 1 cm ahead in x; predicted 3 cm ahead of where the target will be.
    a.answer.measured << 0.1 * a.t_capture + 0.01, 0, -0.2, 0;
    a.answer.predicted << 0.1 * (a.t_capture + 0.1) + 0.03, -0.01, -0.2, 0, 0.1, 0, 0, 0;
    a.wall_round_trip_ms = k < 297 ? 1.0 : 9.0;
    r.add_answer(a);
  }
  r.add_event({8.0, mission::State::kLanded, "touchdown: motors stopped"});
  r.on_touchdown(1.2, false, Eigen::Vector2d(0.3, 0.2), 0.1);  // a hop on the floor at take-off
  r.on_touchdown(8.1, true, Eigen::Vector2d(-0.02, 0), 1.5);    // the landing: the last one counts
  r.set_frames(300, 0);
  r.finish();
  return r;
}

TEST(FlightReport, SummaryFiguresOfAKnownFlight) {
  const auto r = made_up_flight();
  const auto s = r.summarise("landed", true, 10, 4, 0.2);
  EXPECT_TRUE(s.landed);
  EXPECT_NEAR(s.time_to_land_s, 7.0, 1e-9);
  EXPECT_NEAR(s.touchdown_error_m, 0.02, 1e-12);
  EXPECT_NEAR(s.touchdown_speed_mps, 1.5, 1e-12);
  EXPECT_EQ(s.prediction_samples, 240);  // those the drone flew on: in Descend, not in Hover
  EXPECT_NEAR(s.prediction_mean_m.x(), 0.03, 1e-6);
  EXPECT_NEAR(s.prediction_mean_m.y(), -0.01, 1e-6);
  EXPECT_NEAR(s.prediction_rms_m.x(), 0.03, 1e-6);
  EXPECT_NEAR(s.vision_mean_m.x(), 0.01, 1e-6);
  // Over the landing phase (Descend) only: 240 answers, every tenth missed.
  EXPECT_NEAR(s.detection_rate, 216.0 / 240.0, 0.01);
  EXPECT_DOUBLE_EQ(s.latency_p50_ms, 1.0);
  EXPECT_DOUBLE_EQ(s.latency_p99_ms, 9.0);
  // Landed, but the touchdown was not on the platform: not a landing on the target.
  FlightReport off;
  off.set_start(0);
  off.on_touchdown(5, false, Eigen::Vector2d(1, 1), 1);
  EXPECT_FALSE(off.summarise("landed", true, 6, 1, 0.2).landed);
}

// events.csv read back by Python's csv module (what tools/alight_sim.py and a lab's scripts
// read it with): reasons with commas, double quotes, backslashes, line breaks and control
// characters come back byte for byte. Before, they were quoted as JSON strings (\" for a
// quote), which a CSV reader takes apart.
TEST(FlightReport, EventsCsvReadsBackInPythonsCsvModule) {
  FlightReport r;
  const std::vector<std::string> reasons = {"plain",
                                            "marker lost, climbing",
                                            "say \"hi\", twice \"\"",
                                            "a \\ backslash\\",
                                            "two\nlines\r\nand a CR\r",
                                            "tab\tbell\x07escape\x1b[2J",
                                            "",
                                            "\"",
                                            ","};
  for (size_t i = 0; i < reasons.size(); ++i)
    r.add_event({0.5 * static_cast<double>(i), mission::State::kHover, reasons[i]});
  const auto dir =
      std::filesystem::temp_directory_path() / ("alight_events_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string error;
  ASSERT_TRUE(r.write(dir.string(), r.summarise("landed", true, 1, 0, 0), error)) << error;
  const std::string out = testing::python_reads(
      "import csv, sys\n"
      "for row in csv.DictReader(open(sys.argv[1], newline='')):\n"
      "  print(row['t'], row['state'], row['reason'].encode().hex())\n",
      (dir / "events.csv").string());
  std::string want;
  for (size_t i = 0; i < reasons.size(); ++i) {
    char t[32];
    std::snprintf(t, sizeof t, "%g", 0.5 * static_cast<double>(i));
    want += std::string(t) + " Hover " + testing::hex(reasons[i]) + "\n";
  }
  EXPECT_EQ(out, want);
  std::filesystem::remove_all(dir);
}

TEST(FlightReport, WritesItsFilesAndSaysWhenItCannot) {
  const auto r = made_up_flight();
  const auto s = r.summarise("landed", true, 10, 4, 0.2);
  const auto dir = std::filesystem::temp_directory_path() / ("alight_report_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string error;
  ASSERT_TRUE(r.write(dir.string(), s, error)) << error;
  for (const char* f : {"flight.csv", "answers.csv", "timing.csv", "events.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  std::ifstream flight(dir / "flight.csv");
  std::string header, first;
  std::getline(flight, header);
  std::getline(flight, first);
  EXPECT_EQ(header.substr(0, 8), "t,x,y,z,");
  EXPECT_NE(first.find("Hover"), std::string::npos);
  std::ifstream js(dir / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(js)), {});
  EXPECT_NE(json.find("\"landed\": true"), std::string::npos);
  EXPECT_NE(json.find("\"scenario\": \"made_up\""), std::string::npos);
  std::filesystem::remove_all(dir);
  EXPECT_FALSE(r.write((dir / "missing" / "deeper").string(), s, error));
  EXPECT_NE(error.find("cannot write"), std::string::npos);
}

// summary.json read back by Python's json module (what the campaign and the plots read it
// with), refusing NaN and Infinity, which JSON has no number for: text with quotes,
// backslashes, line breaks and control characters comes back byte for byte, a byte that is
// not UTF-8 as U+FFFD, and an undefined figure as null. Before, a line break or a control
// character was written raw (invalid JSON).
TEST(FlightReport, SummaryJsonReadsBackInPythonsJsonModule) {
  Summary s;
  s.outcome = "said \"no\"\nthen\ttab\x01\x1b[2J";
  s.touchdown_error_m = std::nan("");
  s.time_to_land_s = std::numeric_limits<double>::infinity();
  s.control_loop = common::LoopStats{400, 2, 3, 199.5, 120'000, 900'000, 2'000'000};
  // The real-time factor is of the flight, not of the wait for the station before it.
  s.sim_time_s = 12;
  s.wall_time_s = 0.8;
  s.start_wait_s = 0.25;
  const auto dir =
      std::filesystem::temp_directory_path() / ("alight_summary_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = (dir / "summary.json").string();
  std::ofstream(file) << FlightReport::to_json(s, "a\\b \"c\" \xff", 1);
  const std::string out = testing::python_reads(
      "import json, sys\n"
      "def bad(c): raise ValueError(c)\n"
      "d = json.load(open(sys.argv[1]), parse_constant=bad)\n"
      "print(d['scenario'].encode().hex(), d['outcome'].encode().hex())\n"
      "print(d['touchdown_error_m'], d['time_to_land_s'], d['rig_truth'])\n"
      "print(json.dumps(d['control_loop'], sort_keys=True))\n"
      "print(d['real_time_factor'], d['start_wait_s'])\n",
      file);
  const std::string want =
      testing::hex("a\\b \"c\" \xef\xbf\xbd") + " " + testing::hex(s.outcome) +
      "\nNone None None\n" +
      "{\"cycles\": 400, \"jitter_max_us\": 2000.0, \"jitter_p50_us\": 120.0, "
      "\"jitter_p99_us\": 900.0, \"overruns\": 2, \"rate_hz\": 199.5, \"skipped\": 3}\n15.0 0.25\n";
  EXPECT_EQ(out, want);
  std::filesystem::remove_all(dir);
}

TEST(MissionParams, DefaultsMatchTheStructsAndBadValuesAreNamed) {
  auto ok = common::Config::from_string("", "drone_app.yaml");
  const auto c = to_config(ok.get(mission_param_table()));
  EXPECT_DOUBLE_EQ(c.mission.hover_altitude_m, mission::Params{}.hover_altitude_m);
  EXPECT_DOUBLE_EQ(c.flight.descent_rate_mps, FlightParams{}.descent_rate_mps);
  EXPECT_DOUBLE_EQ(c.flight.descent_pause_error_m, FlightParams{}.descent_pause_error_m);
  auto bad = common::Config::from_string("mission:\n  touchdown_height_m: 2.0\n  hover_altitude_m: 1.0\n", "d.yaml");
  try {
    bad.get(mission_param_table());
    ADD_FAILURE() << "accepted a touchdown above the hover";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mission.touchdown_height_m"), std::string::npos) << e.what();
  }
  auto typo = common::Config::from_string("mission:\n  hover_altitude: 1.0\n", "d.yaml");
  EXPECT_THROW(typo.get(mission_param_table()), common::ConfigError);
}

}  // namespace
}  // namespace alight::drone_app::sim_platform
