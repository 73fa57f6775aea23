// `ground_station log export --images`: the recorded frames as PNG, read back through libpng
// and compared with the recorded bytes as libjpeg decodes them (or raw), pixel for pixel.
#include "ground_station/log_images.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "protocol/image_codec.hpp"
#include "protocol/log/flight_log.hpp"

namespace alight::ground_station {
namespace {

namespace lg = protocol::log;
namespace fs = std::filesystem;

// Seven frames: JPEG, but the fourth cut short and the sixth GRAY8 as sent raw.
std::vector<protocol::ImageFrame> write_frames(const std::string& file) {
  lg::Writer log;
  lg::Header header;
  header.program = "log_images_test";
  EXPECT_EQ(log.open(file, header), "");
  protocol::JpegEncoder encoder(90);
  std::vector<protocol::ImageFrame> frames;
  for (int k = 0; k < 7; ++k) {
    protocol::ImageFrame f;
    f.frame_seq = static_cast<uint32_t>(100 + k);
    f.width = 80;
    f.height = 60;
    std::vector<uint8_t> gray(80 * 60);
    for (size_t i = 0; i < gray.size(); ++i)
      gray[i] = static_cast<uint8_t>((i % 80) * 3 + (i / 80) + 20 * k);
    if (k == 5) {
      f.format = protocol::PixelFormat::kGray8;
      f.pixels = gray;
    } else {
      f.format = protocol::PixelFormat::kJpeg;
      EXPECT_FALSE(encoder.encode_gray(gray, 80, 60, f.pixels));
      if (k == 3) f.pixels.resize(f.pixels.size() / 2);
    }
    log.append(lg::MessageRecord{1000 * k, lg::Direction::kReceived, 1, f});
    frames.push_back(f);
  }
  log.close();
  return frames;
}

cv::Mat as_opencv_reads(const protocol::ImageFrame& f) {
  if (f.format == protocol::PixelFormat::kGray8)
    return cv::Mat(f.height, f.width, CV_8UC1, const_cast<uint8_t*>(f.pixels.data())).clone();
  return cv::imdecode(f.pixels, cv::IMREAD_GRAYSCALE);
}

TEST(LogImages, EachFrameIsAPngOfWhatWasRecordedAndABrokenOneIsLeftOut) {
  const auto dir = fs::path(ALIGHT_TEST_OUTPUT_DIR) / "log_images";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "flight.alog").string();
  const auto frames = write_frames(file);
  ASSERT_EQ(run_log_export_images({file, (dir / "all").string()}), 0);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "all"))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  const std::vector<std::string> want = {"frame_000000_seq100.png", "frame_000001_seq101.png",
                                         "frame_000002_seq102.png", "frame_000003_seq104.png",
                                         "frame_000004_seq105.png", "frame_000005_seq106.png"};
  EXPECT_EQ(names, want);
  const int from_frame[] = {0, 1, 2, 4, 5, 6};
  for (size_t i = 0; i < want.size(); ++i) {
    const cv::Mat png = cv::imread((dir / "all" / want[i]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(png.type(), CV_8UC1) << want[i];
    ASSERT_EQ(png.size(), cv::Size(80, 60)) << want[i];
    EXPECT_EQ(
        cv::norm(png, as_opencv_reads(frames[static_cast<size_t>(from_frame[i])]), cv::NORM_INF), 0)
        << want[i];
  }
  // Every third frame: the first, the broken fourth (left out) and the seventh.
  ASSERT_EQ(run_log_export_images({file, (dir / "third").string(), 3}), 0);
  names.clear();
  for (const auto& e : fs::directory_iterator(dir / "third"))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names,
            (std::vector<std::string>{"frame_000000_seq100.png", "frame_000001_seq106.png"}));
}

TEST(LogImages, ADirectoryThatHoldsFilesIsKeptWithoutForce) {
  const auto dir = fs::path(ALIGHT_TEST_OUTPUT_DIR) / "log_images_refusal";
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  const std::string file = (dir / "flight.alog").string();
  write_frames(file);
  std::ofstream(dir / "out" / "frame_000000_seq100.png") << "a lab's own file";
  EXPECT_EQ(run_log_export_images({file, (dir / "out").string()}), 2);
  EXPECT_EQ(fs::file_size(dir / "out" / "frame_000000_seq100.png"), 16u);
  EXPECT_EQ(run_log_export_images({(dir / "missing.alog").string(), (dir / "out2").string()}), 1);
  EXPECT_EQ(run_log_export_images({file, (dir / "out").string(), 1, true}), 0);
  EXPECT_GT(fs::file_size(dir / "out" / "frame_000000_seq100.png"), 16u);
}

}  // namespace
}  // namespace alight::ground_station
