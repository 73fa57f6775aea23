#include "common/clock.hpp"

#include <thread>

namespace alight::common {

Nanos SteadyClock::now() const {
  return std::chrono::duration_cast<Nanos>(std::chrono::steady_clock::now().time_since_epoch());
}

void SteadyClock::sleep_until(Nanos deadline) {
  std::this_thread::sleep_until(std::chrono::steady_clock::time_point{
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(deadline)});
}

void ManualClock::sleep_until(Nanos deadline) {
  if (deadline > now_) now_ = deadline;
}

}  // namespace alight::common
