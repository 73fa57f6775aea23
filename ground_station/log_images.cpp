#include "ground_station/log_images.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "ground_station/log_commands.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/log/flight_log.hpp"

namespace alight::ground_station {

int run_log_export_images(const LogImagesOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(o.dir, ec) && !fs::is_empty(o.dir, ec) && !o.force) {
    spdlog::critical("log export: {} already holds files (--force writes into it)", o.dir);
    return 2;
  }
  fs::create_directories(o.dir, ec);
  if (ec) {
    spdlog::critical("log export: {}: {}", o.dir, ec.message());
    return 1;
  }
  protocol::ImageDecoder decoder;
  std::vector<uint8_t> gray;
  uint64_t seen = 0, written = 0, undecodable = 0;
  bool failed = false;
  const auto stats = each_record(o.file, [&](const protocol::log::Record& r) {
    const auto* m = std::get_if<protocol::log::MessageRecord>(&r);
    const auto* f = m ? std::get_if<protocol::ImageFrame>(&m->message) : nullptr;
    if (!f || failed || seen++ % static_cast<uint64_t>(o.every) != 0) return;
    // A frame the station would refuse is left out; a JPEG it takes is decoded again by OpenCV,
    // whose exact DCT gives the corners a calibration measures without the station's fast
    // DCT's few grey levels of error.
    if (decoder.to_gray(*f, gray)) {
      ++undecodable;
      return;
    }
    const cv::Mat image = f->format == protocol::PixelFormat::kJpeg
                              ? cv::imdecode(f->pixels, cv::IMREAD_GRAYSCALE)
                              : cv::Mat(f->height, f->width, CV_8UC1, gray.data());
    const auto path =
        fs::path(o.dir) / fmt::format("frame_{:06d}_seq{}.png", written, f->frame_seq);
    if (!cv::imwrite(path.string(), image)) {
      spdlog::critical("log export: cannot write {}", path.string());
      failed = true;
      return;
    }
    ++written;
  });
  if (!stats || failed) return 1;
  if (undecodable)
    spdlog::warn("log export: {} frame(s) did not decode and were left out", undecodable);
  spdlog::info("log export: {} of the log's {} frames into {}", written, seen, o.dir);
  return 0;
}

}  // namespace alight::ground_station
