// libFuzzer target: FlightCore::step fed cycles whose every number comes from the input, finite
// or not (NaN, infinities, denormals, 1e300, any int64 stamp). Beyond "no crash, no sanitizer
// report": every motor thrust it commands is finite and within the motors' range, and while
// the motors are on they are never all at zero.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>

#include "drone_app/flight_core.hpp"

namespace {

using namespace alight::drone_app;
namespace protocol = alight::protocol;

// Aborts, saying which contract broke, so that libFuzzer keeps the input.
#define check(ok) (void)((ok) || (std::fprintf(stderr, "broken: %s (%s:%d)\n", #ok, __FILE__, __LINE__), std::abort(), 0))

// Reads numbers off the input; zeros once it runs out.
struct Reader {
  std::span<const uint8_t> in;
  template <class T>
  T next() {
    T v{};
    if (in.size() >= sizeof(T)) {
      std::memcpy(&v, in.data(), sizeof(T));
      in = in.subspan(sizeof(T));
    } else {
      in = {};
    }
    return v;
  }
  double real() { return next<double>(); }
  Eigen::Vector3d vec() { return {real(), real(), real()}; }
  bool flag() { return next<uint8_t>() & 1; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const control::ControlConfig control;
  FlightCore core(control, mission::Params{}, FlightParams{});
  Reader r{{data, size}};
  int64_t now = 1'000'000'000;
  for (int cycle = 0; cycle < 64 && !r.in.empty(); ++cycle) {
    FlightInputs in;
    const uint8_t present = r.next<uint8_t>();
    now += r.flag() ? r.next<int64_t>() % 1'000'000'000 : 5'000'000;
    in.now_ns = r.flag() ? r.next<int64_t>() : now;
    if (present & 1) in.imu = hal::ImuSample{r.next<int64_t>(), r.vec(), r.vec()};
    if (present & 2) {
      hal::PoseSample p{in.now_ns, r.vec(), Eigen::Quaterniond(r.real(), r.real(), r.real(), r.real()), r.vec(), r.flag()};
      if (r.flag()) p.time_ns = r.next<int64_t>();
      in.pose = p;
    }
    if (present & 4) in.altitude = hal::AltitudeSample{r.next<int64_t>(), r.real()};
    if (present & 8) {
      protocol::TargetState t;
      t.capture_time_ns = r.next<int64_t>();
      t.detected = r.flag();
      t.filter_valid = r.flag();
      for (int i = 0; i < 8; ++i) t.predicted[i] = r.real();
      for (int i = 0; i < 8; ++i) t.covariance_diag[i] = r.real();
      t.prediction_horizon_s = r.real();
      in.target = t;
    }
    if (present & 16) in.target_mocap = TargetMocap{r.next<int64_t>(), {r.real(), r.real(), r.real(), r.real()}, {r.real(), r.real()}};
    if (present & 32) in.battery = hal::BatterySample{in.now_ns, r.real(), r.real()};
    in.link_up = r.flag();
    in.link_down_s = r.real();
    const uint8_t cmd = r.next<uint8_t>();
    in.start = cmd & 1;
    in.land = cmd & 2;
    in.abort = cmd & 4;
    in.kill = (cmd & 0xF8) == 0xF8;
    in.moving_platform = present & 64;
    const double dt = r.flag() ? r.real() : 0.005;
    const auto out = core.step(in, dt);
    double sum = 0;
    for (const double n : out.motor_n) {
      check(std::isfinite(n) && n >= control.mixer.min_motor_n && n <= control.mixer.max_motor_n);
      sum += n;
    }
    check(!out.motors_on || out.state == mission::State::kArmed || sum > 0);
  }
  return 0;
}
