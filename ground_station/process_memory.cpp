#include "ground_station/process_memory.hpp"

#include <malloc.h>

namespace alight::ground_station {

void keep_freed_memory() {
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  mallopt(M_MMAP_THRESHOLD, 16 << 20);
}

}  // namespace alight::ground_station
