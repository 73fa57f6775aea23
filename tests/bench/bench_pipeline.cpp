// The ground pipeline per 320x240 frame, one core: frame received (decoded from the wire) ->
// TargetState encoded for the wire, with the stage breakdown, for a drone tracking the target
// at several heights (region of interest in use, as in flight). Frames are GRAY8 and JPEG.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "common/histogram.hpp"
#include "common/quaternion.hpp"
#include "ground_station/frame_handler.hpp"
#include "protocol/codec.hpp"
#include "protocol/image_codec.hpp"
#include "sim/marker_renderer.hpp"
#include "station_benchmark_main.hpp"

namespace {

using namespace alight;

std::vector<std::vector<uint8_t>> wire_frames(double h, bool jpeg) {
  const common::CameraModel cam;
  const sim::MarkerRenderer r(cam, common::default_earuco_layout());
  std::mt19937 rng(1);
  sim::RenderOptions o;
  o.blur_sigma_px = 1;
  o.noise_sigma = 3;
  protocol::JpegEncoder enc(85);
  std::vector<std::vector<uint8_t>> out;
  for (int k = 0; k < 120; ++k) {
    // The drone hovers h above the plate, drifting slowly, camera looking down.
    const auto T = sim::camera_above_target(h, 0.03 * std::sin(0.05 * k), 0.02 * std::cos(0.05 * k), 0.3);
    const cv::Mat img = r.render(T, o, rng);
    protocol::ImageFrame f;
    f.capture_time_ns = 1'000'000'000LL + k * 16'666'667LL;
    f.frame_seq = static_cast<uint32_t>(k);
    f.width = 320;
    f.height = 240;
    f.pose_valid = true;
    f.p_world_body = Eigen::Vector3d(0, 0, -0.2 - h);
    if (jpeg) {
      f.format = protocol::PixelFormat::kJpeg;
      enc.encode_gray({img.data, img.total()}, 320, 240, f.pixels);
    } else {
      f.pixels.assign(img.data, img.data + img.total());
    }
    out.push_back(protocol::encode_frame(f, static_cast<uint32_t>(k)));
  }
  return out;
}

void BM_Pipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  const double h = state.range(0) / 10.0;
  const bool jpeg = state.range(1) != 0;
  const auto frames = wire_frames(h, jpeg);
  common::SteadyClock clock;
  common::CameraExtrinsics ext;
  ext.q_body_cam = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  ground_station::FrameHandler handler(clock, common::CameraModel{}, common::default_earuco_layout(), ext,
                                       ground_station::estimation::FilterParams{});
  common::DurationHistogram total, decode, detect, pose, filter;
  std::vector<uint8_t> reply;
  size_t i = 0;
  int64_t capture = 0;
  int detected = 0, n = 0;
  protocol::FrameDecoder d;  // one a connection, as in the server
  for (auto _ : state) {
    const auto& bytes = frames[i++ % frames.size()];
    const auto t0 = clock.now();
    protocol::Message m;
    // As the server reads a socket: the decoder takes what it has room for, a piece at a time.
    std::span<const uint8_t> input(bytes);
    protocol::DecodeResult r;
    do {
      r = d.feed(input);
      input = input.subspan(r.consumed);
    } while (r.status == protocol::DecodeStatus::kNeedMore && !input.empty());
    if (r.status != protocol::DecodeStatus::kComplete) {
      state.SkipWithError(("the frame did not decode: " + r.error.message()).c_str());
      break;
    }
    if (const auto e = protocol::decode_message(d.frame(), m)) {
      state.SkipWithError(("the message did not decode: " + e.message()).c_str());
      break;
    }
    auto& f = std::get<protocol::ImageFrame>(m);
    f.capture_time_ns = (capture += 16'666'667);  // keep time moving across repetitions
    const auto a = handler.handle(f);
    reply.clear();
    protocol::encode_frame(a, 1, reply);
    total.add((clock.now() - t0).count());
    decode.add(a.decode_ns);
    detect.add(a.detect_ns);
    pose.add(a.pose_ns);
    filter.add(a.filter_ns);
    detected += a.detected;
    ++n;
  }
  state.counters["p50_us"] = total.quantile(0.5) / 1e3;
  state.counters["p99_us"] = total.quantile(0.99) / 1e3;
  state.counters["decode_us"] = decode.quantile(0.5) / 1e3;
  state.counters["detect_us"] = detect.quantile(0.5) / 1e3;
  state.counters["pose_us"] = pose.quantile(0.5) / 1e3;
  state.counters["filter_us"] = filter.quantile(0.5) / 1e3;
  state.counters["detected_pct"] = 100.0 * detected / std::max(1, n);
}
BENCHMARK(BM_Pipeline)->ArgsProduct({{5, 10, 20, 40}, {0, 1}})->ArgNames({"h_dm", "jpeg"})->Unit(benchmark::kMicrosecond)->MinTime(0.5);

}  // namespace

int main(int argc, char** argv) { return alight::bench::station_benchmark_main(argc, argv); }
