// The simulator's costs on this machine: one physics step (RK4 airframe, vehicle, mocap
// feeds), and one camera frame drawn sharp, with the paper scenario's blur, and with the
// heavy-blur scenario's, through the shipped lens and through a distorted one, and with the
// paper's blur from 0.3 to 4 m. A lockstep run draws 60 frames and steps 1000 times per
// simulated second, so these bound its real-time factor. Each frame is drawn twice: by the
// camera's fast path, and (the *_Reference lines) by the path the simulator used before it,
// MarkerRenderer::render for each subframe, in the same run. And the fast path on one thread
// and on two.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "common/camera_config.hpp"
#include "sim/world.hpp"

namespace {

using namespace alight;

sim::Scenario scenario(const char* name) {
  auto cfg = common::Config::from_file(common::config_path(std::string("scenarios/") + name + ".yaml"));
  return sim::load_scenario(cfg);
}

void BM_PhysicsStep(benchmark::State& state) {
  const auto s = scenario("paper_moving");
  const auto camera = common::load_camera_model(common::config_path(s.camera_files.calibration));
  const auto layout = common::load_marker_layout(common::config_path(s.camera_files.layout));
  sim::World w(s, camera, layout, common::extrinsics(s.camera_files));
  const std::array<double, 4> hover{1.03, 1.03, 1.03, 1.03};
  for (auto _ : state) benchmark::DoNotOptimize(w.step(hover, 0.001));
}
BENCHMARK(BM_PhysicsStep);

// Draws frames at `height_m` over the plate while the camera moves `speed` m/s across it; with
// `distorted`, through a lens with barrel distortion; with `reference`, the old way.
void draw(benchmark::State& state, const char* name, double height_m, double speed, bool distorted, bool reference) {
  const auto s = scenario(name);
  auto camera = common::load_camera_model(common::config_path(s.camera_files.calibration));
  if (distorted) camera.dist = {-0.25, 0.08, 0.001, -0.0005, 0};
  const auto layout = common::load_marker_layout(common::config_path(s.camera_files.layout));
  auto params = s.camera;
  params.reference_render = reference;
  sim::CameraSim cam(camera, layout, params, 1);
  std::vector<Eigen::Isometry3d> poses;
  const int n = std::max(1, static_cast<int>(s.camera.exposure_s * 1000));
  for (int i = 0; i <= n; ++i) poses.push_back(sim::camera_above_target(height_m, speed * i * 0.001));
  state.counters["subframes"] = cam.subframes_for(poses.front(), poses.back());
  for (auto _ : state) benchmark::DoNotOptimize(cam.capture(poses, 0.0));
}

void render(benchmark::State& state, const char* name, double speed, bool distorted, bool reference) {
  draw(state, name, 1.2, speed, distorted, reference);
}

// The paper scenario's blur from 0.3 to 4 m (the argument: the height in cm). The lower, the
// more of the image the plate covers, and a landing spends most of its frames below 1.5 m.
void render_by_height(benchmark::State& state, bool reference) {
  draw(state, "paper_moving", static_cast<double>(state.range(0)) / 100, 0.3, false, reference);
}
// The same at 0.3 and 1.2 m on one thread and on two (the argument: the threads), as a
// lockstep flight draws (drone_app's --render-threads). Time is wall time.
void render_on_threads(benchmark::State& state, double height_m) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  draw(state, "paper_moving", height_m, 0.3, false, false);
  cv::setNumThreads(1);
}
BENCHMARK_CAPTURE(render_on_threads, At30cm, 0.3)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_on_threads, At120cm, 1.2)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, Still, "paper_moving", 0.0, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, PaperBlur, "paper_moving", 0.3, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, HeavyBlur, "blur_dropouts", 0.6, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, PaperBlurDistorted, "paper_moving", 0.3, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, HeavyBlurDistorted, "blur_dropouts", 0.6, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_by_height, PaperBlur, false)->Arg(30)->Arg(50)->Arg(80)->Arg(120)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, Still_Reference, "paper_moving", 0.0, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, PaperBlur_Reference, "paper_moving", 0.3, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, HeavyBlur_Reference, "blur_dropouts", 0.6, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, PaperBlurDistorted_Reference, "paper_moving", 0.3, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, HeavyBlurDistorted_Reference, "blur_dropouts", 0.6, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_by_height, PaperBlur_Reference, true)->Arg(30)->Arg(50)->Arg(80)->Arg(120)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // One thread, as each of a campaign's runs draws (see drone_app/main.cpp), but where a
  // benchmark says otherwise.
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
