// The V4L2 camera's conversions to GRAY8, for every uncompressed pixel format it takes, with
// the rows' padding a driver may add, and the errors a device that is not a camera gives
// (Motion-JPEG: v4l2_mjpeg_test).
#include "drone_app/platform/v4l2/v4l2_camera.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>

#include "drone_app/platform/v4l2/camera_format.hpp"

namespace alight::drone_app::v4l2 {
namespace {

// A 4x2 image's luma 1..8, in each packed 4:2:2 order, rows padded to 12 bytes.
std::vector<uint8_t> packed(PixelFormat f) {
  std::vector<uint8_t> out;
  for (int y = 0; y < 2; ++y) {
    for (int pair = 0; pair < 2; ++pair) {
      const uint8_t y0 = static_cast<uint8_t>(1 + 4 * y + 2 * pair), y1 = y0 + 1, u = 200, v = 100;
      switch (f) {
        case PixelFormat::kUyvy:
          out.insert(out.end(), {u, y0, v, y1});
          break;
        case PixelFormat::kVyuy:
          out.insert(out.end(), {v, y0, u, y1});
          break;
        case PixelFormat::kYuyv:
          out.insert(out.end(), {y0, u, y1, v});
          break;
        default:
          out.insert(out.end(), {y0, v, y1, u});
          break;  // YVYU
      }
    }
    out.insert(out.end(), {9, 9, 9, 9});  // the padding
  }
  return out;
}

TEST(CameraFormat, EachPacked422OrderGivesItsLumaWithPaddedRows) {
  for (const auto f :
       {PixelFormat::kUyvy, PixelFormat::kVyuy, PixelFormat::kYuyv, PixelFormat::kYvyu}) {
    GrayConverter c({f, 4, 2, 12});
    std::vector<uint8_t> gray;
    ASSERT_TRUE(c.convert(packed(f), gray)) << fourcc_text(fourcc(f));
    EXPECT_EQ(gray, (std::vector<uint8_t>{1, 2, 3, 4, 5, 6, 7, 8})) << fourcc_text(fourcc(f));
  }
}

TEST(CameraFormat, RowsWithNoBytesPerLineArePacked) {
  // A driver that leaves bytesperline 0: UYVY rows of 2 bytes a pixel, a luma plane of 1.
  const std::vector<uint8_t> uyvy = {200, 1, 100, 2, 200, 3, 100, 4,
                                     200, 5, 100, 6, 200, 7, 100, 8};
  std::vector<uint8_t> gray;
  ASSERT_TRUE(GrayConverter({PixelFormat::kUyvy, 4, 2, 0}).convert(uyvy, gray));
  EXPECT_EQ(gray, (std::vector<uint8_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  const std::vector<uint8_t> grey = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_TRUE(GrayConverter({PixelFormat::kGrey, 4, 2, 0}).convert(grey, gray));
  EXPECT_EQ(gray, grey);
}

TEST(CameraFormat, PlanarFormatsGiveTheirLumaPlane) {
  // 4x2 with rows of 6 bytes, then the chroma, which must not be read as luma.
  const std::vector<uint8_t> nv12 = {1, 2, 3, 4, 0, 0, 5, 6, 7, 8, 0, 0, 128, 128, 128, 128};
  for (const auto f : {PixelFormat::kGrey, PixelFormat::kNv12, PixelFormat::kNv21,
                       PixelFormat::kYu12, PixelFormat::kYv12}) {
    GrayConverter c({f, 4, 2, 6});
    std::vector<uint8_t> gray;
    ASSERT_TRUE(c.convert(nv12, gray)) << fourcc_text(fourcc(f));
    EXPECT_EQ(gray, (std::vector<uint8_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  }
}

TEST(CameraFormat, ABufferThatCannotHoldTheFrameIsRefused) {
  std::vector<uint8_t> gray;
  const auto uyvy = packed(PixelFormat::kUyvy);
  GrayConverter ok({PixelFormat::kUyvy, 4, 2, 12});
  // The last row's luma ends at byte 12 + 8: one byte less is a frame cut short.
  EXPECT_FALSE(ok.convert(std::span(uyvy).first(19), gray));
  EXPECT_TRUE(ok.convert(std::span(uyvy).first(20), gray));
  GrayConverter odd({PixelFormat::kUyvy, 3, 2, 12});
  EXPECT_FALSE(odd.convert(uyvy, gray));
  GrayConverter narrow({PixelFormat::kUyvy, 4, 2, 6});  // rows shorter than their pixels
  EXPECT_FALSE(narrow.convert(uyvy, gray));
  GrayConverter empty({PixelFormat::kGrey, 0, 2, 6});
  EXPECT_FALSE(empty.convert(uyvy, gray));
}

TEST(CameraFormat, FourccsAreV4l2sAndTimestampsMonotonic) {
  EXPECT_EQ(fourcc(PixelFormat::kYuyv), V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(fourcc_text(fourcc(PixelFormat::kMjpeg)), "MJPG");
  EXPECT_EQ(fourcc_text(fourcc(PixelFormat::kYu12)), "YU12");
  EXPECT_EQ(fourcc_text(0x01020304), "????");
  EXPECT_EQ(v4l2_capture_time_ns(5, 250, true, 123), 5'000'250'000);
  EXPECT_EQ(v4l2_capture_time_ns(1'700'000'005, 0, false, 1'700'000'000'000'000'000),
            5'000'000'000);
}

TEST(DeviceWatch, AGoneOrSilentCameraIsLostAndALostFrameIsNot) {
  DeviceWatch w;  // three seconds of silence
  w.opened(0);
  EXPECT_EQ(w.failed(0, 0, 2'500'000'000), "");  // a poll that timed out, 2.5 s in
  EXPECT_EQ(w.failed(0, EIO, 600'000'000), "");  // one frame the driver could not give
  EXPECT_EQ(w.failed(POLLERR, 0, 700'000'000), "the device reports an error or hung up");
  EXPECT_EQ(w.failed(POLLHUP, 0, 700'000'000), "the device reports an error or hung up");
  EXPECT_EQ(w.failed(0, ENODEV, 700'000'000), "VIDIOC_DQBUF: No such device");
  EXPECT_EQ(w.failed(0, 0, 3'100'000'000), "no frame for 3100 ms");
  EXPECT_EQ(w.failed(0, EIO, 3'100'000'000),
            "no frame for 3100 ms (VIDIOC_DQBUF: Input/output error)");
  w.frame(3'050'000'000);
  EXPECT_EQ(w.failed(0, 0, 3'100'000'000), "");
}

TEST(V4l2Camera, ADeviceThatIsMissingOrNoCameraSaysSo) {
  common::SteadyClock clock;
  V4l2Camera missing({.device = "/nonexistent/video0"}, clock);
  EXPECT_EQ(missing.open().rfind("camera: /nonexistent/video0: open: No such file", 0), 0u);
  V4l2Camera not_a_camera(
      {.device = "/dev/null", .width = 640, .height = 480, .format = PixelFormat::kYuyv}, clock);
  const auto why = not_a_camera.open();
  EXPECT_NE(why.find("/dev/null: VIDIOC_S_FMT 640x480 YUYV"), std::string::npos) << why;
  EXPECT_FALSE(not_a_camera.next_frame());
}

}  // namespace
}  // namespace alight::drone_app::v4l2
