#pragma once

#include <benchmark/benchmark.h>

#include "ground_station/process_memory.hpp"

namespace alight::bench {

// The main of a benchmark that times the ground station's pipeline: with the station's
// allocator settings, since without them page faults took most of a detection's time, which
// the station does not pay.
inline int station_benchmark_main(int argc, char** argv) {
  ground_station::keep_freed_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace alight::bench
