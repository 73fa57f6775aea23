#pragma once

#include <string>

// `ground_station log export FILE --images DIR [--every N]`: the camera's frames in a log as
// GRAY8 PNG files, so that a camera is calibrated from a
// recording (`ground_station calibrate ... DIR/*.png`): the AR.Drone 2's bottom camera has no
// other way out. Every Nth frame of the log, in the log's order, is written as
// frame_<k>_seq<frame_seq>.png, k counting the frames written.
namespace alight::ground_station {

struct LogImagesOptions {
  std::string file;
  std::string dir;
  int every = 1;
  bool force = false;  // write into a directory that already holds files
};

// 0 when written (frames that do not decode are skipped and counted, with a warning), 1 when
// the log cannot be read or a file not written, 2 when DIR holds files and force is not set.
int run_log_export_images(const LogImagesOptions& o);

}  // namespace alight::ground_station
