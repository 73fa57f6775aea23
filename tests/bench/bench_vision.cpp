// Detection + pose per frame (one core): OpenCV's default detector alone, ours on the whole
// frame, ours on a region of interest around the last detection (the tracking case), at
// 320x240 and 640x480, for the eArUco seen from several heights with 1 px blur and noise 3;
// and (BM_Versus) the three on the same frames in turn, with ours as a ratio of OpenCV's;
// (BM_NoMarker) the whole-frame search where no marker is in view, as while the drone searches.
#include <benchmark/benchmark.h>

#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>

#include "common/clock.hpp"
#include "common/histogram.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "sim/marker_renderer.hpp"
#include "station_benchmark_main.hpp"

namespace {

using namespace alight;
using namespace alight::ground_station::vision;

common::CameraModel camera(int width) {
  common::CameraModel c;
  const double s = width / 320.0;
  c.width = width;
  c.height = static_cast<int>(240 * s);
  c.fx = c.fy = 320 * s;
  c.cx = (c.width - 1) / 2.0;
  c.cy = (c.height - 1) / 2.0;
  return c;
}

// 64 frames at the given height: random heading, tilt up to 5 degrees, offset up to 5 cm.
// With `before` and `next`, each frame's predecessor and successor at 60 Hz, the camera moving
// 1 cm per metre of height a frame (3 px in the image; 0.6 m/s at 1 m) and turning half a
// degree (30 deg/s): the tracking case.
std::vector<cv::Mat> frames(const common::CameraModel& cam, double h, double noise = 3, std::vector<cv::Mat>* before = nullptr,
                            std::vector<cv::Mat>* next = nullptr) {
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer r(cam, layout);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  sim::RenderOptions o;
  o.blur_sigma_px = cam.width / 320.0;
  o.noise_sigma = noise;
  std::vector<cv::Mat> out;
  for (int k = 0; k < 64; ++k) {
    const double x = 0.05 * u(rng), y = 0.05 * u(rng), yaw = M_PI * u(rng), roll = 0.09 * u(rng), pitch = 0.09 * u(rng);
    out.push_back(r.render(sim::camera_above_target(h, x, y, yaw, roll, pitch), o, rng));
    for (const double s : {-1.0, 1.0}) {
      auto* to = s < 0 ? before : next;
      if (to) to->push_back(r.render(sim::camera_above_target(h, x + s * 0.007 * h, y + s * 0.007 * h, yaw + s * 0.009, roll, pitch), o, rng));
    }
  }
  return out;
}

// OpenCV's detector with its default parameters, as a lab without ours would run it.
struct OpenCvDefault {
  cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(common::default_earuco_layout().dictionary_id());
  cv::Ptr<cv::aruco::DetectorParameters> defaults = cv::aruco::DetectorParameters::create();
  // The markers it finds.
  size_t detect(const cv::Mat& img) const {
    std::vector<int> ids;
    std::vector<std::vector<cv::Point2f>> corners;
    cv::aruco::detectMarkers(img, dict, corners, ids, defaults);
    return ids.size();
  }
};

void report(benchmark::State& state, const common::DurationHistogram& t, int found, int n) {
  state.counters["p50_us"] = static_cast<double>(t.quantile(0.5)) / 1e3;
  state.counters["p99_us"] = static_cast<double>(t.quantile(0.99)) / 1e3;
  state.counters["found_pct"] = 100.0 * found / std::max(1, n);
}

enum class Mode { kOpenCvDefault, kFullFrame, kRoi };

void BM_Detect(benchmark::State& state, Mode mode) {
  cv::setNumThreads(1);
  const int width = static_cast<int>(state.range(0));
  const double h = static_cast<double>(state.range(1)) / 10.0;
  const auto cam = camera(width);
  const auto imgs = frames(cam, h);
  const auto layout = common::default_earuco_layout();
  const MarkerDetector detector(layout);
  const PoseEstimator poses(cam, layout);
  const OpenCvDefault opencv_default;
  // The tracking case: the region found in each frame's own previous detection.
  std::vector<cv::Rect> hints;
  for (const auto& img : imgs) hints.push_back(detector.detect(img).region);
  common::DurationHistogram t;
  common::SteadyClock clock;
  size_t i = 0;
  int found = 0, n = 0;
  for (auto _ : state) {
    const cv::Mat& img = imgs[i % imgs.size()];
    const auto t0 = clock.now();
    if (mode == Mode::kOpenCvDefault) {
      found += opencv_default.detect(img) > 0;
    } else {
      const auto d = detector.detect(img, mode == Mode::kRoi ? std::optional<cv::Rect>(hints[i % hints.size()]) : std::nullopt);
      if (!d.markers.empty()) {
        const auto p = poses.solve(d.markers.front(), {});
        benchmark::DoNotOptimize(p);
        ++found;
      }
    }
    t.add((clock.now() - t0).count());
    ++i;
    ++n;
  }
  report(state, t, found, n);
}

// Ours on the whole frame, on the tracked region, and tracking (from the last frame's
// detections into the next frame), and OpenCV's default detector, taking turns on each frame,
// so that the ratios compare the same frames at the same moment of a noisy machine: ours /
// OpenCV's p50, below 1 where ours is faster. At noise 3 (the realistic frames) and 8
// (blur_dropouts' sensor), where ours searches a smoothed copy.
void BM_Versus(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto cam = camera(320);
  std::vector<cv::Mat> befores, nexts;
  const auto imgs = frames(cam, static_cast<double>(state.range(0)) / 10.0, static_cast<double>(state.range(1)), &befores, &nexts);
  const auto layout = common::default_earuco_layout();
  const MarkerDetector detector(layout);
  const OpenCvDefault opencv_default;
  // Each frame's detections as a flight has them: found in the frame before, tracked into it.
  std::vector<Detections> previous;
  for (size_t k = 0; k < imgs.size(); ++k) {
    const auto first = detector.detect(befores[k]);
    previous.push_back(detector.detect(imgs[k], first.region, &first));
  }
  common::DurationHistogram opencv, full, roi, tracked;
  common::SteadyClock clock;
  size_t i = 0;
  int tracked_frames = 0;
  for (auto _ : state) {
    const size_t k = i % imgs.size();
    const cv::Mat& img = imgs[k];
    auto t0 = clock.now();
    benchmark::DoNotOptimize(opencv_default.detect(img));
    opencv.add((clock.now() - t0).count());
    t0 = clock.now();
    benchmark::DoNotOptimize(detector.detect(img));
    full.add((clock.now() - t0).count());
    t0 = clock.now();
    benchmark::DoNotOptimize(detector.detect(img, previous[k].region));
    roi.add((clock.now() - t0).count());
    t0 = clock.now();
    const auto d = detector.detect(nexts[k], previous[k].region, &previous[k]);
    tracked.add((clock.now() - t0).count());
    tracked_frames += d.tracked;
    ++i;
  }
  const auto p50 = [](const common::DurationHistogram& h) { return static_cast<double>(h.quantile(0.5)) / 1e3; };
  state.counters["opencv_p50_us"] = p50(opencv);
  state.counters["full_p50_us"] = p50(full);
  state.counters["roi_p50_us"] = p50(roi);
  state.counters["roi_p99_us"] = static_cast<double>(roi.quantile(0.99)) / 1e3;
  state.counters["track_p50_us"] = p50(tracked);
  state.counters["track_p99_us"] = static_cast<double>(tracked.quantile(0.99)) / 1e3;
  state.counters["tracked_pct"] = 100.0 * tracked_frames / static_cast<double>(std::max<size_t>(1, i));
  state.counters["full_vs_opencv"] = p50(full) / p50(opencv);
  state.counters["track_vs_opencv"] = p50(tracked) / p50(opencv);
}
BENCHMARK(BM_Versus)
    ->ArgNames({"h_dm", "noise"})
    ->ArgsProduct({{3, 5, 10, 20, 40}, {3, 8}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.3);

// Frames of the floor alone (the camera 1.2 m up, 3 m off the plate), ours on the whole frame
// and OpenCV's default in turn. Ours costs more here than on a frame with a marker: where the
// noise has it search a smoothed copy and that finds nothing, it searches the image itself too,
// unless the altitude (altitude:1, as the station has it) says the marker cannot be small.
void BM_NoMarker(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto cam = camera(320);
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer r(cam, layout);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  sim::RenderOptions o;
  o.noise_sigma = static_cast<double>(state.range(0));
  std::vector<cv::Mat> imgs;
  for (int k = 0; k < 32; ++k) {
    const double a = M_PI * u(rng);
    imgs.push_back(r.render(
        sim::camera_above_target(1.2, 3 * std::cos(a), 3 * std::sin(a), M_PI * u(rng), 0, 0), o,
        rng));
  }
  const MarkerDetector detector(layout);
  double outer_m = 0;
  for (const auto& m : layout.markers) outer_m = std::max(outer_m, m.side_m);
  const double least_side = state.range(1) ? smallest_side_px(cam, outer_m, 1.2) : 0;
  const OpenCvDefault opencv_default;
  common::DurationHistogram opencv, full;
  common::SteadyClock clock;
  size_t i = 0;
  int false_markers = 0;
  for (auto _ : state) {
    const cv::Mat& img = imgs[i++ % imgs.size()];
    auto t0 = clock.now();
    benchmark::DoNotOptimize(opencv_default.detect(img));
    opencv.add((clock.now() - t0).count());
    t0 = clock.now();
    false_markers +=
        static_cast<int>(detector.detect(img, std::nullopt, nullptr, least_side).markers.size());
    full.add((clock.now() - t0).count());
  }
  if (false_markers > 0) state.SkipWithError("a marker was found on the bare floor");
  const double ours = static_cast<double>(full.quantile(0.5)) / 1e3,
               theirs = static_cast<double>(opencv.quantile(0.5)) / 1e3;
  state.counters["opencv_p50_us"] = theirs;
  state.counters["full_p50_us"] = ours;
  state.counters["full_p99_us"] = static_cast<double>(full.quantile(0.99)) / 1e3;
  state.counters["full_vs_opencv"] = ours / theirs;
}
BENCHMARK(BM_NoMarker)
    ->ArgNames({"noise", "altitude"})
    ->ArgsProduct({{3, 8}, {0, 1}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.3);

void sizes(benchmark::internal::Benchmark* b) {
  for (int w : {320, 640}) {
    for (int h10 : {5, 10, 20, 40}) b->Args({w, h10});
  }
  b->ArgNames({"width", "h_dm"})->Unit(benchmark::kMicrosecond)->MinTime(0.3);
}

BENCHMARK_CAPTURE(BM_Detect, opencv_default, Mode::kOpenCvDefault)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Detect, ours_full_frame, Mode::kFullFrame)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Detect, ours_roi, Mode::kRoi)->Apply(sizes);

}  // namespace

int main(int argc, char** argv) { return alight::bench::station_benchmark_main(argc, argv); }
