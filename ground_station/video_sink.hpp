#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "ground_station/safe_names.hpp"

namespace alight::ground_station {

// Where annotated frames go: an MP4 (H.264 through OpenCV's FFmpeg) or a Motion-JPEG AVI
// (OpenCV's own encoder, so no codec library is needed), by the file's extension, and, when
// asked and a display exists, a live window. Opened lazily on the first frame, whose size fixes
// the video's.
class VideoSink {
 public:
  VideoSink(std::string path, bool view, double fps);
  ~VideoSink();

  void add(const cv::Mat& bgr);
  uint64_t frames() const { return frames_; }
  bool failed() const { return failed_; }
  const std::string& path() const { return path_; }  // an .avi where an .mp4 could not be written

 private:
  void open(const cv::Size& size);
  std::string path_;
  bool view_;
  double fps_;
  cv::VideoWriter writer_;
  bool failed_ = false;
  uint64_t frames_ = 0;
};

// One video a drone, so that two drones' frames do not interleave in one file: the first
// drone's into `path` (and the live window), each other drone's beside it, named for it
// (run.mp4, then run-ardrone2-02.mp4). Thread-safe: the pipelines' workers add to it.
class VideoSinks {
 public:
  VideoSinks(std::string path, bool view, double fps)
      : path_(std::move(path)), view_(view), fps_(fps) {}
  void add(const std::string& drone_id, const cv::Mat& bgr);
  std::string path_of(const std::string& drone_id);  // the file a drone's frames go to

 private:
  VideoSink& sink(const std::string& drone_id);  // with mu_ held

  std::mutex mu_;
  std::string path_;
  bool view_;
  double fps_;
  std::map<std::string, std::unique_ptr<VideoSink>> sinks_;
  SafeNames names_;
};

}  // namespace alight::ground_station
