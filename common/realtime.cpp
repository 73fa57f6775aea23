#include "common/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace alight::common {

std::string make_realtime(int priority, bool lock_memory) {
  std::string problems;
  sched_param sp{};
  sp.sched_priority = priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc != 0) {
    problems = "SCHED_FIFO priority " + std::to_string(priority) + " refused (" + std::strerror(rc) +
               "): run as root, or grant CAP_SYS_NICE, or an rtprio limit in /etc/security/limits.conf";
  }
  if (lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int e = errno;
    if (!problems.empty()) problems += "; ";
    problems += std::string("mlockall refused (") + std::strerror(e) +
                "): run as root, or raise the memlock limit (ulimit -l)";
  }
  return problems;
}

}  // namespace alight::common
