#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "protocol/log/flight_log.hpp"

// `ground_station log info|export` and `ground_station replay`: the recorder's files, read back.
namespace alight::ground_station {

struct LogInfoOptions {
  std::string file;
};
struct LogExportOptions {
  std::string file;
  std::string csv_dir;
};
struct LogPlotOptions {
  std::string file;
  std::string out_dir;  // empty: FILE without .alog, plus "-plots"
};
struct ReplayOptions {
  std::string file;
  std::string kf_file;                 // empty: the recorded run's preset
  std::vector<std::string> overrides;  // after the recorded run's own
  std::string json;                    // write the figures here too
};

struct TuneOptions {
  std::vector<std::string> files;
  std::string kf_file;  // the start; empty: the first log's recorded preset
  std::string space;
  double holdout = 0.3;
  int max_evals = 400;
  int jobs = 0;
  std::string out;      // empty: kf_tuned.yaml in the working directory
  bool force = false;   // overwrite out
  std::string json;
};

// Every record of a log file to `each`, in file order, read as a stream (memory stays bounded
// however long the log); nullopt (the reason logged) when the file cannot be opened. With
// warn, what the reader skipped (damaged records, a cut end) is logged after.
std::optional<protocol::log::ReadStats> each_record(
    const std::string& file, const std::function<void(const protocol::log::Record&)>& each,
    bool warn = true);

int run_log_info(const LogInfoOptions& o);
int run_tune(const TuneOptions& o);
int run_log_export(const LogExportOptions& o);
int run_log_plot(const LogPlotOptions& o);
int run_replay(const ReplayOptions& o);

}  // namespace alight::ground_station
