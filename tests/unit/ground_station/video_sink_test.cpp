// The annotated view's file, read back by OpenCV's FFmpeg demuxer and decoder.
#include "ground_station/video_sink.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

namespace alight::ground_station {
namespace {

cv::Mat frame(int k) {
  cv::Mat m(240, 320, CV_8UC3, cv::Scalar(40, 90, 160));
  cv::circle(m, {40 + 4 * k, 120}, 25, cv::Scalar(255, 255, 255), cv::FILLED);
  return m;
}

// A camera at 15 frames a second: the stamp of frame k.
int64_t at_15hz(int k) { return 1'000'000'000 + k * 1'000'000'000LL / 15; }

// Each frame read back as it was written, within what a lossy codec leaves (a few grey levels
// on average), the file's codec the one its extension asks for, at the frames' own rate.
void expect_read_back(const std::string& path, const char* codec, int frames, double fps = 15) {
  cv::VideoCapture in(path);
  ASSERT_TRUE(in.isOpened()) << path;
  EXPECT_NEAR(in.get(cv::CAP_PROP_FPS), fps, 0.01 * fps) << path;
  const int fourcc = static_cast<int>(in.get(cv::CAP_PROP_FOURCC));
  const std::string got{static_cast<char>(fourcc & 0xff), static_cast<char>((fourcc >> 8) & 0xff),
                        static_cast<char>((fourcc >> 16) & 0xff),
                        static_cast<char>((fourcc >> 24) & 0xff)};
  EXPECT_EQ(got, codec) << path;
  cv::Mat f;
  int n = 0;
  while (in.read(f)) {
    ASSERT_EQ(f.size(), cv::Size(320, 240));
    EXPECT_LT(cv::norm(f, frame(n), cv::NORM_L1) / f.total() / 3, 4.0) << path << " frame " << n;
    ++n;
  }
  EXPECT_EQ(n, frames) << path;
}

TEST(VideoSink, AnMp4IsH264AndAnAviMotionJpeg) {
  const auto dir = std::filesystem::path(ALIGHT_TEST_OUTPUT_DIR) / "video_sink";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* name : {"view.mp4", "view.avi"}) {
    VideoSink sink((dir / name).string(), false);
    for (int k = 0; k < 40; ++k) sink.add(frame(k), at_15hz(k));
    EXPECT_FALSE(sink.failed());
    EXPECT_EQ(sink.path(), (dir / name).string());
  }
  expect_read_back((dir / "view.mp4").string(), "avc1", 40);
  expect_read_back((dir / "view.avi").string(), "MJPG", 40);
  EXPECT_LT(std::filesystem::file_size(dir / "view.mp4"),
            std::filesystem::file_size(dir / "view.avi") / 3);
}

// Two drones' frames, interleaved as their pipelines deliver them, each into its own file; a
// drone whose id would climb out of the directory stays in it.
TEST(VideoSinks, EachDroneHasItsOwnFileBesideTheFirst) {
  const auto dir = std::filesystem::path(ALIGHT_TEST_OUTPUT_DIR) / "video_sinks";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string base = (dir / "run.mp4").string();
  {
    VideoSinks videos(base, false);
    for (int k = 0; k < 20; ++k) {
      videos.add("ardrone2-01", frame(k), at_15hz(k));
      if (k % 2 == 0) videos.add("ardrone2-02", frame(k / 2), at_15hz(k));
      if (k < 5) videos.add("../../x", frame(k), at_15hz(k));
    }
    EXPECT_EQ(videos.path_of("ardrone2-01"), base);
    EXPECT_EQ(videos.path_of("ardrone2-02"), (dir / "run-ardrone2-02.mp4").string());
    EXPECT_EQ(videos.path_of("../../x"), (dir / "run-.._.._x.mp4").string());
  }
  expect_read_back(base, "avc1", 20);
  expect_read_back((dir / "run-ardrone2-02.mp4").string(), "avc1", 10, 7.5);  // every other frame
  expect_read_back((dir / "run-.._.._x.mp4").string(), "avc1", 5);
}

TEST(VideoSink, AFileThatCannotBeWrittenLeavesTheStationRunning) {
  VideoSink sink("/nonexistent/dir/view.mp4", false);
  for (int k = 0; k < 35; ++k) sink.add(frame(k), at_15hz(k));
  EXPECT_TRUE(sink.failed());
  EXPECT_EQ(sink.frames(), 35u);
}

// The rate is the frames' count over their span: lost frames slow it, so that the video
// lasts as long as the flight; stamps that give no span (one frame, equal or backward stamps)
// give the camera's 60; a rate out of reason is held to [1, 240].
TEST(VideoSink, TheRateIsTheFramesOwn) {
  EXPECT_NEAR(frame_rate_of({0, 16'666'667, 33'333'333, 50'000'000}), 60, 0.01);
  EXPECT_NEAR(frame_rate_of({0, 100'000'000, 300'000'000, 400'000'000}), 7.5, 1e-9);  // one lost
  EXPECT_EQ(frame_rate_of({}), 60);
  EXPECT_EQ(frame_rate_of({5}), 60);
  EXPECT_EQ(frame_rate_of({5, 5, 5}), 60);
  EXPECT_EQ(frame_rate_of({9'000'000'000, 1'000'000'000}), 60);
  EXPECT_EQ(frame_rate_of({0, 1}), 240);
  EXPECT_EQ(frame_rate_of({0, 100'000'000'000}), 1);
}

}  // namespace
}  // namespace alight::ground_station
