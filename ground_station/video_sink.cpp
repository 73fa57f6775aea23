#include "ground_station/video_sink.hpp"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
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

void VideoSink::open(const cv::Size& size) {
  // An .mp4 is H.264 through OpenCV's FFmpeg backend (a tenth of the MJPEG's size), or MPEG-4
  // part 2 where that FFmpeg has no H.264 encoder; anything else, or an FFmpeg that writes
  // neither, is a Motion-JPEG AVI from OpenCV's own encoder.
  if (path_.ends_with(".mp4")) {
    for (const int fourcc : {cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                             cv::VideoWriter::fourcc('m', 'p', '4', 'v')}) {
      if (writer_.open(path_, cv::CAP_FFMPEG, fourcc, fps_, size)) return;
    }
    const std::string avi = path_.substr(0, path_.size() - 4) + ".avi";
    spdlog::warn(
        "video: cannot write {} (no FFmpeg encoder for it, or no such directory); trying {}", path_,
        avi);
    path_ = avi;
  }
  writer_.open(path_, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_,
               size);
  // Quality 75 keeps a minute of 640x480 at about 25 MB rather than 140.
  if (writer_.isOpened()) writer_.set(cv::VIDEOWRITER_PROP_QUALITY, 75);
  if (!writer_.isOpened()) {
    spdlog::error("video: cannot write {}; going on without the video", path_);
    failed_ = true;
  }
}

void VideoSink::add(const cv::Mat& bgr) {
  if (!path_.empty() && !failed_) {
    if (!writer_.isOpened()) open(bgr.size());
    if (writer_.isOpened()) writer_.write(bgr);
  }
  if (view_) {
    cv::imshow("alight ground station", bgr);
    cv::waitKey(1);
  }
  ++frames_;
}

VideoSink& VideoSinks::sink(const std::string& drone_id) {
  if (const auto it = sinks_.find(drone_id); it != sinks_.end()) return *it->second;
  std::string path = path_;
  if (!sinks_.empty() && !path.empty()) {
    const std::filesystem::path p(path_);
    path = (p.parent_path() /
            (p.stem().string() + "-" + names_.name_of(drone_id) + p.extension().string()))
               .string();
  }
  auto& s = sinks_[drone_id];
  s = std::make_unique<VideoSink>(path, view_ && sinks_.size() == 1, fps_);
  return *s;
}

void VideoSinks::add(const std::string& drone_id, const cv::Mat& bgr) {
  std::lock_guard lock(mu_);
  sink(drone_id).add(bgr);
}

std::string VideoSinks::path_of(const std::string& drone_id) {
  std::lock_guard lock(mu_);
  return sink(drone_id).path();
}

}  // namespace alight::ground_station
