#pragma once

namespace alight::ground_station {

// Every frame, each session's thread allocates and frees the vision pipeline's images (some
// of them inside OpenCV's calls, out of reach of a buffer kept by us). By default glibc gives
// that memory back to the kernel as soon as it is free, by trimming the thread's heap or
// unmapping a block of 128 kB or more, and takes page faults to get it again at the next
// frame, which took most of OpenCV's detector's time on a markerless 320x240 frame. This
// keeps it instead, up to 64 MB free per heap. Called first thing by the ground station and by
// the benchmarks that time its pipeline, so that they time what it does.
void keep_freed_memory();

}  // namespace alight::ground_station
