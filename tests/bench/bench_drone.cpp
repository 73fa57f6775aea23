// drone_app figures (not pass/fail): the controller's step time, and the achieved rate and
// jitter of the fixed-rate loop on this machine at 200 Hz and 1 kHz (real steady clock, no
// SCHED_FIFO: an ordinary process on a shared machine).
#include <benchmark/benchmark.h>

#include "common/fixed_rate_loop.hpp"
#include "drone_app/control/attitude_estimator.hpp"
#include "drone_app/control/quadrotor_control.hpp"
#include "drone_app/mission/mission.hpp"

namespace {

using namespace alight;
using namespace alight::drone_app;

void BM_ControllerStep(benchmark::State& state) {
  // One cycle of the flight loop's pure work: attitude estimate, mission, position and
  // attitude laws, mixer.
  control::AttitudeEstimator est;
  est.reset(Eigen::Vector3d(0, 0, -9.81), nullptr);
  const control::PositionGains pg;
  const control::AttitudeGains ag;
  const control::Mixer mixer(control::MixerParams{});
  const mission::Params mp;
  mission::Inputs in;
  in.target_fresh = true;
  Eigen::Vector3d p(0.1, -0.2, -1.4), v(0.05, 0, 0);
  double t = 0;
  for (auto _ : state) {
    t += 0.005;
    est.update(Eigen::Vector3d(0.01, -0.02, 0.005), Eigen::Vector3d(0.1, 0.05, -9.8), nullptr, 0.005);
    const auto tr = mission::next(mission::State::kDescend, in, mp);
    benchmark::DoNotOptimize(tr);
    const auto cmd = control::position_control(p, v, Eigen::Vector3d(0.2, -0.1, -1.2 + 0.01 * std::sin(t)), Eigen::Vector3d::Zero(), 0.3, pg);
    const auto tau = control::attitude_torque(est.attitude(), cmd.q_d, est.rate(Eigen::Vector3d(0.01, 0, 0)), ag);
    const auto out = mixer.mix(cmd.thrust_n, tau);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_ControllerStep);

void BM_FixedRateLoop(benchmark::State& state) {
  const int hz = static_cast<int>(state.range(0));
  common::SteadyClock clock;
  for (auto _ : state) {
    common::FixedRateLoop loop(clock, common::Nanos(1'000'000'000 / hz));
    for (int i = 0; i < hz * 2; ++i) loop.wait_next();  // two seconds
    const auto s = loop.stats();
    state.counters["rate_hz"] = s.achieved_rate_hz;
    state.counters["jitter_p50_us"] = static_cast<double>(s.jitter_p50_ns) / 1e3;
    state.counters["jitter_p99_us"] = static_cast<double>(s.jitter_p99_ns) / 1e3;
    state.counters["jitter_max_us"] = static_cast<double>(s.jitter_max_ns) / 1e3;
    state.counters["overruns"] = static_cast<double>(s.overruns);
  }
}
BENCHMARK(BM_FixedRateLoop)->Arg(200)->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
