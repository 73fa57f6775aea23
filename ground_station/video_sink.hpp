#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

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

}  // namespace alight::ground_station
