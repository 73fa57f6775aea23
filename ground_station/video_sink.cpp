#include "ground_station/video_sink.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <opencv2/highgui.hpp>

namespace alight::ground_station {

namespace {
// Frames held to measure the rate before the file is opened: half a second at 60 Hz.
constexpr size_t kRateFrames = 30;
}  // namespace

double frame_rate_of(const std::vector<int64_t>& capture_times_ns) {
  if (capture_times_ns.size() < 2) return 60;
  const double span_s =
      static_cast<double>(capture_times_ns.back() - capture_times_ns.front()) * 1e-9;
  if (!(span_s > 0)) return 60;
  return std::clamp(static_cast<double>(capture_times_ns.size() - 1) / span_s, 1.0, 240.0);
}

VideoSink::VideoSink(std::string path, bool view) : path_(std::move(path)), view_(view) {
  if (view_ && !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
    spdlog::warn("video: --view asked for, but there is no display; the video file is still written");
    view_ = false;
  }
}

VideoSink::~VideoSink() {
  if (!waiting_.empty()) write_waiting();
  if (writer_.isOpened()) {
    writer_.release();
    spdlog::info("video: {} frames written to {}", frames_, path_);
  }
  if (view_) cv::destroyAllWindows();
}

void VideoSink::write_waiting() {
  std::vector<int64_t> stamps;
  for (const auto& [frame, t] : waiting_) stamps.push_back(t);
  const double fps = frame_rate_of(stamps);
  open(waiting_.front().first.size(), fps);
  if (writer_.isOpened()) {
    spdlog::info("video: {} at {:.1f} frames a second, from the frames' capture stamps", path_,
                 fps);
    for (const auto& [frame, t] : waiting_) writer_.write(frame);
  }
  waiting_.clear();
}

void VideoSink::open(const cv::Size& size, double fps) {
  // An .mp4 is H.264 through OpenCV's FFmpeg backend (a tenth of the MJPEG's size), or MPEG-4
  // part 2 where that FFmpeg has no H.264 encoder; anything else, or an FFmpeg that writes
  // neither, is a Motion-JPEG AVI from OpenCV's own encoder.
  if (path_.ends_with(".mp4")) {
    for (const int fourcc : {cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                             cv::VideoWriter::fourcc('m', 'p', '4', 'v')}) {
      if (writer_.open(path_, cv::CAP_FFMPEG, fourcc, fps, size)) return;
    }
    const std::string avi = path_.substr(0, path_.size() - 4) + ".avi";
    spdlog::warn(
        "video: cannot write {} (no FFmpeg encoder for it, or no such directory); trying {}", path_,
        avi);
    path_ = avi;
  }
  writer_.open(path_, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size);
  // Quality 75 keeps a minute of 640x480 at about 25 MB rather than 140.
  if (writer_.isOpened()) writer_.set(cv::VIDEOWRITER_PROP_QUALITY, 75);
  if (!writer_.isOpened()) {
    spdlog::error("video: cannot write {}; going on without the video", path_);
    failed_ = true;
  }
}

void VideoSink::add(const cv::Mat& bgr, int64_t capture_time_ns) {
  if (!path_.empty() && !failed_) {
    if (writer_.isOpened()) {
      writer_.write(bgr);
    } else {
      waiting_.emplace_back(bgr.clone(), capture_time_ns);
      if (waiting_.size() == kRateFrames) write_waiting();
    }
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
  s = std::make_unique<VideoSink>(path, view_ && sinks_.size() == 1);
  return *s;
}

void VideoSinks::add(const std::string& drone_id, const cv::Mat& bgr, int64_t capture_time_ns) {
  std::lock_guard lock(mu_);
  sink(drone_id).add(bgr, capture_time_ns);
}

std::string VideoSinks::path_of(const std::string& drone_id) {
  std::lock_guard lock(mu_);
  return sink(drone_id).path();
}

}  // namespace alight::ground_station
