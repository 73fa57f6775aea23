#pragma once

#include <string>

namespace alight::common {

// Puts the calling thread under SCHED_FIFO at `priority` (1..99) and, when lock_memory is set,
// locks the process's pages in RAM (mlockall), so that neither the scheduler nor a page fault
// delays a control cycle. Returns an empty string on success, or what failed and how to allow
// it; the thread carries on with normal scheduling then.
std::string make_realtime(int priority, bool lock_memory);

}  // namespace alight::common
