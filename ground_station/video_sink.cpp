#include "ground_station/video_sink.hpp"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <opencv2/highgui.hpp>

namespace alight::ground_station {

VideoSink::VideoSink(std::string path, bool view, double fps) : path_(std::move(path)), view_(view), fps_(fps) {
  if (view_ && !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
    spdlog::warn("video: --view asked for, but there is no display; the video file is still written");
    view_ = false;
  }
}

VideoSink::~VideoSink() {
  if (writer_.isOpened()) {
    writer_.release();
    spdlog::info("video: {} frames written to {}", frames_, path_);
  }
  if (view_) cv::destroyAllWindows();
}

void VideoSink::add(const cv::Mat& bgr) {
  if (!path_.empty() && !failed_) {
    if (!writer_.isOpened()) {
      writer_.open(path_, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_, bgr.size());
      // Quality 75 keeps a minute of 640x480 at about 25 MB rather than 140.
      if (writer_.isOpened()) writer_.set(cv::VIDEOWRITER_PROP_QUALITY, 75);
      if (!writer_.isOpened()) {
        spdlog::error("video: cannot write {}; going on without the video", path_);
        failed_ = true;
      }
    }
    if (writer_.isOpened()) writer_.write(bgr);
  }
  if (view_) {
    cv::imshow("alight ground station", bgr);
    cv::waitKey(1);
  }
  ++frames_;
}

}  // namespace alight::ground_station
