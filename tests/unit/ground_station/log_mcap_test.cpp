// `ground_station log export --mcap`: a log as MCAP, read back by the official reader
// (@mcap/core from the npm registry, pinned in tests/tools/package-lock.json): every record
// by its stream reader with the CRCs checked, every message through the file's index.
#include "ground_station/log_mcap.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "../python_reads.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/log/flight_log.hpp"

namespace alight::ground_station {
namespace {

namespace lg = protocol::log;
using nlohmann::json;

constexpr int64_t kClockAtStart = 5'000'000'000;
constexpr int64_t kUnixAtStart = 1'797'182'180'123'456'789;

json mcap_reads(const std::string& file) {
  const std::string out = testing::output_of(
      "node '" + std::string(ALIGHT_SOURCE_DIR) + "/tests/tools/mcap_read.mjs'", file);
  try {
    return json::parse(out);
  } catch (const json::exception&) {
    ADD_FAILURE() << "@mcap/core: " << out;
    return {};
  }
}

std::string hex(const std::vector<uint8_t>& b) {
  return testing::hex(std::string(b.begin(), b.end()));
}

struct Written {
  std::vector<std::vector<uint8_t>> jpegs;
  std::vector<uint8_t> gray;
};

// A flight's worth of every record the export reads, the camera's frames large enough (with
// `filler` bytes after a real JPEG) to fill several 1 MiB chunks.
Written write_log(const std::string& file, const std::vector<std::string>& bodies,
                  const std::vector<std::string>& events, size_t filler) {
  Written w;
  lg::Writer log;
  lg::Header header;
  header.program = "log_mcap_test";
  header.clock_at_start_ns = kClockAtStart;
  header.unix_at_start_ns = kUnixAtStart;
  EXPECT_EQ(log.open(file, header), "");
  std::vector<uint8_t> gray(64 * 48);
  for (size_t i = 0; i < gray.size(); ++i) gray[i] = static_cast<uint8_t>(i * 7);
  protocol::JpegEncoder encoder(80);
  std::mt19937 rng(3);
  for (int k = 0; k < 30; ++k) {
    const int64_t t = kClockAtStart + 1'000'000 * (k + 1);
    protocol::ImageFrame f;
    f.capture_time_ns = t - 500;
    f.frame_seq = static_cast<uint32_t>(k);
    f.width = 64;
    f.height = 48;
    f.format = protocol::PixelFormat::kJpeg;
    gray[0] = static_cast<uint8_t>(k);
    EXPECT_FALSE(encoder.encode_gray(gray, 64, 48, f.pixels));
    for (size_t i = 0; i < filler; ++i) f.pixels.push_back(static_cast<uint8_t>(rng()));
    w.jpegs.push_back(f.pixels);
    log.append(lg::MessageRecord{t, lg::Direction::kReceived, 1, f});
    protocol::TargetState s;
    s.capture_time_ns = f.capture_time_ns;
    s.frame_seq = f.frame_seq;
    s.detected = k % 3 != 0;
    s.filter_valid = k > 0;
    s.measured << 0.1 * k, -0.2, -0.2, 0.5;
    s.filtered.head<4>() << 0.1 * k, -0.21, -0.2, 0.5;
    s.predicted.head<4>() << 0.1 * k + 0.05, -0.21, -0.2, 0.5;
    s.covariance_diag.setConstant(1e-4);
    log.append(lg::MessageRecord{t + 100, lg::Direction::kSent, 1, s});
    for (size_t b = 0; b < bodies.size(); ++b) {
      lg::MocapRecord m;
      m.time_ns = t + 200 + static_cast<int64_t>(b);
      m.body = bodies[b];
      m.p_world = Eigen::Vector3d(k, b, -1.5);
      m.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ()));
      log.append(m);
    }
  }
  protocol::ImageFrame raw;
  raw.width = 64;
  raw.height = 48;
  raw.format = protocol::PixelFormat::kGray8;
  raw.pixels = gray;
  w.gray = gray;
  log.append(lg::MessageRecord{kClockAtStart + 40'000'000, lg::Direction::kReceived, 1, raw});
  protocol::Telemetry te;
  te.phase_name = "Descend";
  te.last_transition = "aligned";
  te.loop_rate_hz = 200;
  log.append(lg::MessageRecord{kClockAtStart + 41'000'000, lg::Direction::kReceived, 1, te});
  protocol::Command c;
  c.command_id = 7;
  c.kind = protocol::CommandKind::kLand;
  log.append(lg::MessageRecord{kClockAtStart + 42'000'000, lg::Direction::kSent, 1, c});
  protocol::CommandAck a;
  a.command_id = 7;
  a.kind = protocol::CommandKind::kLand;
  a.accepted = true;
  a.reason = "landing";
  log.append(lg::MessageRecord{kClockAtStart + 43'000'000, lg::Direction::kReceived, 1, a});
  for (size_t i = 0; i < events.size(); ++i) {
    log.append(lg::EventRecord{kClockAtStart + 44'000'000 + static_cast<int64_t>(i), events[i]});
  }
  log.close();
  return w;
}

TEST(LogMcap, TheOfficialReaderReadsEveryRecordAndMessageBack) {
  const auto dir = std::filesystem::path(ALIGHT_TEST_OUTPUT_DIR) / "log_mcap";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "flight.alog").string(), out = (dir / "flight.mcap").string();
  // Two names that are one topic once their space is replaced, and one that is not UTF-8.
  const std::vector<std::string> bodies = {"drone", "ugv one", "ugv_one", "\xff"};
  const std::vector<std::string> events = {"mission: Descend (aligned)",
                                           "quote \" comma , line\nbreak \x07", "latin-1 caf\xe9"};
  const Written w = write_log(file, bodies, events, 60'000);
  ASSERT_EQ(run_log_export_mcap({file, out}), 0);

  const json r = mcap_reads(out);
  ASSERT_TRUE(r.is_object());
  // 30 frames of 60 kB: two chunks at least, each with its message indexes.
  EXPECT_GE(r["chunks"].get<int>(), 2);
  EXPECT_EQ(r["records"]["Chunk"], r["chunks"]);
  EXPECT_GE(r["records"]["MessageIndex"].get<int>(), 2);
  EXPECT_EQ(r["records"]["Header"], 1);
  EXPECT_EQ(r["records"]["DataEnd"], 1);
  EXPECT_EQ(r["records"]["Footer"], 1);
  EXPECT_EQ(r["records"]["Statistics"], 1);
  const auto& topics = r["topics"];
  const auto count = [&](const std::string& topic) { return topics[topic]["messages"].size(); };
  EXPECT_EQ(count("/camera"), 30u);
  EXPECT_EQ(count("/camera/raw"), 1u);
  EXPECT_EQ(count("/target_state"), 30u);
  EXPECT_EQ(count("/target/measured"), 20u);
  EXPECT_EQ(count("/target/filtered"), 29u);
  EXPECT_EQ(count("/target/predicted"), 29u);
  EXPECT_EQ(count("/telemetry"), 1u);
  EXPECT_EQ(count("/commands"), 1u);
  EXPECT_EQ(count("/command_acks"), 1u);
  EXPECT_EQ(count("/events"), 3u);
  for (const char* t : {"/mocap/drone", "/mocap/ugv_one", "/mocap/ugv_one_2", "/mocap/_"}) {
    EXPECT_EQ(count(t), 30u) << t;
    EXPECT_EQ(topics[t]["schema"], "foxglove.PoseInFrame") << t;
  }
  size_t total = 0;
  for (const auto& [topic, t] : topics.items()) {
    total += t["messages"].size();
    EXPECT_EQ(t["encoding"], "json") << topic;
  }
  EXPECT_EQ(r["statistics"]["messages"].get<size_t>(), total);
  EXPECT_EQ(r["statistics"]["channels"].get<size_t>(), topics.size());
  for (const auto& [name, s] : r["schemas"].items()) {
    EXPECT_EQ(s["encoding"], "jsonschema") << name;
    EXPECT_EQ(s["title"], name);
  }
  EXPECT_EQ(topics["/camera"]["schema"], "foxglove.CompressedImage");
  EXPECT_EQ(topics["/camera/raw"]["schema"], "foxglove.RawImage");
  EXPECT_EQ(topics["/events"]["schema"], "foxglove.Log");

  // The JPEGs byte for byte, on the log's time in Unix nanoseconds.
  for (size_t k = 0; k < 30; ++k) {
    const auto& m = topics["/camera"]["messages"][k];
    EXPECT_EQ(m["message"]["data"], hex(w.jpegs[k])) << k;
    EXPECT_EQ(m["message"]["format"], "jpeg");
    const int64_t unix_ns = kUnixAtStart + 1'000'000 * static_cast<int64_t>(k + 1);
    EXPECT_EQ(m["log_time"], std::to_string(unix_ns));
    EXPECT_EQ(m["message"]["timestamp"]["sec"], unix_ns / 1'000'000'000);
    EXPECT_EQ(m["message"]["timestamp"]["nsec"], unix_ns % 1'000'000'000);
    EXPECT_EQ(m["sequence"], k);
  }
  const auto& raw = topics["/camera/raw"]["messages"][0]["message"];
  EXPECT_EQ(raw["data"], hex(w.gray));
  EXPECT_EQ(raw["encoding"], "mono8");
  EXPECT_EQ(raw["step"], 64);
  // A pose as written; a heading as a turn about z.
  const auto& ugv = topics["/mocap/ugv_one"]["messages"][4]["message"]["pose"];
  EXPECT_DOUBLE_EQ(ugv["position"]["x"].get<double>(), 4);
  EXPECT_DOUBLE_EQ(ugv["position"]["y"].get<double>(), 1);
  EXPECT_NEAR(ugv["orientation"]["z"].get<double>(), std::sin(0.2), 1e-12);
  const auto& predicted = topics["/target/predicted"]["messages"][0]["message"]["pose"];
  EXPECT_NEAR(predicted["position"]["x"].get<double>(), 0.15, 1e-12);
  EXPECT_NEAR(predicted["orientation"]["w"].get<double>(), std::cos(0.25), 1e-12);
  EXPECT_EQ(topics["/target_state"]["messages"][1]["message"]["covariance_diag"].size(), 8u);
  EXPECT_EQ(topics["/target_state"]["messages"][1]["message"]["marker_used"], "none");
  // Text as written; bytes that are not UTF-8 become U+FFFD.
  EXPECT_EQ(topics["/events"]["messages"][1]["message"]["message"], events[1]);
  EXPECT_EQ(topics["/events"]["messages"][2]["message"]["message"], "latin-1 caf\xef\xbf\xbd");
  EXPECT_EQ(topics["/events"]["messages"][0]["message"]["level"], 2);
  EXPECT_EQ(topics["/command_acks"]["messages"][0]["message"]["reason"], "landing");
}

// An existing file is kept without --force; a log that cannot be read leaves nothing behind and
// the file that was there as it was.
TEST(LogMcap, AnExistingFileOrAnUnreadableLogLosesNothing) {
  const auto dir = std::filesystem::path(ALIGHT_TEST_OUTPUT_DIR) / "log_mcap_refusals";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "flight.alog").string(), out = (dir / "flight.mcap").string();
  write_log(file, {"drone"}, {"event"}, 0);
  std::ofstream(out) << "a lab's own file";
  const auto contents = [&] {
    return std::string(std::istreambuf_iterator<char>(std::ifstream(out).rdbuf()), {});
  };
  EXPECT_EQ(run_log_export_mcap({file, out}), 2);
  EXPECT_EQ(contents(), "a lab's own file");
  EXPECT_EQ(run_log_export_mcap({(dir / "missing.alog").string(), out, true}), 1);
  EXPECT_EQ(contents(), "a lab's own file");
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
  EXPECT_EQ(run_log_export_mcap({file, out, true}), 0);
  EXPECT_EQ(mcap_reads(out)["topics"]["/mocap/drone"]["messages"].size(), 30u);
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
}

}  // namespace
}  // namespace alight::ground_station
