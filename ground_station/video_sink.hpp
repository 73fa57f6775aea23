#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <utility>
#include <vector>

#include "ground_station/safe_names.hpp"

namespace alight::ground_station {

// Where annotated frames go: an MP4 (H.264 through OpenCV's FFmpeg) or a Motion-JPEG AVI
// (OpenCV's own encoder, so no codec library is needed), by the file's extension, and, when
// asked and a display exists, a live window. The file is opened once its first frames have
// come, at the rate their capture stamps show (so that the video plays in the flight's own
// time, whatever the camera's rate and however many frames the link lost), and the first
// frame's size fixes the video's.
class VideoSink {
 public:
  VideoSink(std::string path, bool view);
  ~VideoSink();

  // A frame captured at capture_time_ns (any one clock: only the differences count).
  void add(const cv::Mat& bgr, int64_t capture_time_ns);
  uint64_t frames() const { return frames_; }
  bool failed() const { return failed_; }
  const std::string& path() const { return path_; }  // an .avi where an .mp4 could not be written

 private:
  void open(const cv::Size& size, double fps);
  void write_waiting();
  std::string path_;
  bool view_;
  std::vector<std::pair<cv::Mat, int64_t>> waiting_;  // frames before the file is open
  cv::VideoWriter writer_;
  bool failed_ = false;
  uint64_t frames_ = 0;
};

// One video a drone, so that two drones' frames do not interleave in one file: the first
// drone's into `path` (and the live window), each other drone's beside it, named for it
// (run.mp4, then run-ardrone2-02.mp4). Thread-safe: the pipelines' workers add to it.
class VideoSinks {
 public:
  VideoSinks(std::string path, bool view) : path_(std::move(path)), view_(view) {}
  void add(const std::string& drone_id, const cv::Mat& bgr, int64_t capture_time_ns);
  std::string path_of(const std::string& drone_id);  // the file a drone's frames go to

 private:
  VideoSink& sink(const std::string& drone_id);  // with mu_ held

  std::mutex mu_;
  std::string path_;
  bool view_;
  std::map<std::string, std::unique_ptr<VideoSink>> sinks_;
  SafeNames names_;
};

// Frames a second of frames captured at these stamps, in their order: their count over their
// span, within [1, 240]; 60 (the AR.Drone 2's camera) when the stamps give no span.
double frame_rate_of(const std::vector<int64_t>& capture_times_ns);

}  // namespace alight::ground_station
