// Writes ground-station logs for the tests and benchmarks that read logs at scale:
//   make_flight_log OUT --megabytes N   a flight at 60 Hz with N MB of 320x240 camera frames, the
//                                       live answers, the drone's telemetry and the target's mocap
//                                       (enough for log info, log export, replay and tune)
//   make_flight_log OUT --crafted N     N bytes of frame headers, one every 16 bytes, each with a
//                                       right check word announcing a 2 MiB frame, then one record
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "protocol/log/flight_log.hpp"
#include "protocol/log/recorder.hpp"

namespace lg = alight::protocol::log;
namespace protocol = alight::protocol;

namespace {

int write_flight(const std::string& out, const std::string& config_dir, double megabytes) {
  lg::Header header;
  header.program = "make_flight_log";
  header.clock = "steady";
  header.config = lg::config_snapshot({{"config", config_dir + "/ground_station.yaml"},
                                       {"kf", config_dir + "/kf_paper_moving.yaml"},
                                       {"calibration", config_dir + "/camera_ardrone2_bottom.yaml"},
                                       {"layout", config_dir + "/marker_earuco.yaml"}},
                                      {});
  lg::Writer w;
  if (const auto why = w.open(out, header); !why.empty()) {
    std::fprintf(stderr, "%s\n", why.c_str());
    return 1;
  }
  protocol::ImageFrame frame;
  frame.width = 320;
  frame.height = 240;
  frame.format = protocol::PixelFormat::kGray8;
  frame.pose_valid = true;
  frame.p_world_body = {0, 0, -1.5};
  frame.pixels.assign(size_t{frame.width} * frame.height, 128);
  const auto limit = static_cast<uint64_t>(megabytes * 1e6);
  for (uint32_t i = 0; w.bytes() < limit; ++i) {
    const int64_t t = int64_t{i} * 16'666'667;
    // The target drives along x at 0.2 m/s and is measured where it is.
    const Eigen::Vector3d target(0.2 * t * 1e-9, 0.1 * std::sin(t * 1e-9), 0);
    lg::MocapRecord m;
    m.time_ns = t;
    m.body = "target";
    m.p_world = target;
    m.server_time_s = t * 1e-9;
    w.append(m);
    frame.capture_time_ns = t;
    frame.frame_seq = i;
    w.append(lg::MessageRecord{t + 1'000'000, lg::Direction::kReceived, 1, frame});
    protocol::TargetState s;
    s.capture_time_ns = t;
    s.frame_seq = i;
    s.detected = true;
    s.measured << target, 0;
    w.append(lg::MessageRecord{t + 3'000'000, lg::Direction::kSent, 1, s});
    if (i % 6 == 0) {
      protocol::Telemetry te;
      te.time_ns = t;
      te.phase_name = "Descend";
      w.append(lg::MessageRecord{t + 2'000'000, lg::Direction::kReceived, 1, te});
    }
  }
  w.close();
  return w.write_errors() == 0 ? 0 : 1;
}

int write_crafted(const std::string& out, size_t bytes) {
  std::FILE* f = std::fopen(out.c_str(), "wbx");
  if (!f) {
    std::perror(out.c_str());
    return 1;
  }
  std::vector<uint8_t> data;
  for (uint32_t i = 0; data.size() < bytes; ++i) {
    uint8_t h[protocol::kHeaderSize];
    protocol::write_header(h, static_cast<uint8_t>(lg::RecordType::kEvent), 0, protocol::kMaxPayload, i);
    data.insert(data.end(), h, h + sizeof h);
  }
  lg::encode_record(lg::EventRecord{1, "the one good record"}, 0, data);
  const bool ok = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  return std::fclose(f) == 0 && ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("writes large or crafted flight logs for tests and benchmarks");
  std::string out, config_dir = ALIGHT_CONFIG_DIR;
  double megabytes = 0;
  size_t crafted = 0;
  app.add_option("out", out, "the log to write (must not exist)")->required();
  auto* mb = app.add_option("--megabytes", megabytes, "a flight of this many MB");
  app.add_option("--crafted", crafted, "this many bytes of false frame starts")->excludes(mb);
  app.add_option("--config-dir", config_dir, "where the configuration recorded in the header is");
  CLI11_PARSE(app, argc, argv);
  return crafted > 0 ? write_crafted(out, crafted) : write_flight(out, config_dir, megabytes);
}
