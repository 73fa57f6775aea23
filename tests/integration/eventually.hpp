#pragma once

#include <chrono>
#include <thread>

namespace alight::testing {

// Polls cond until it holds or the timeout passes: for tests that wait on other threads and
// sockets, with a timeout generous enough for a loaded CI machine.
template <class F>
bool eventually(F cond, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return cond();
}

}  // namespace alight::testing
