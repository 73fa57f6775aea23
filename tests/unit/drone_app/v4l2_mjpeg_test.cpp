// The V4L2 camera's Motion-JPEG, as Pillow (an encoder not ours, installed by
// toolchain/deps-host.txt) writes a USB camera's 4:2:2 colour JPEG: decoded to its luma. On the
// host only: Python is not there under QEMU.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "../python_reads.hpp"
#include "drone_app/platform/v4l2/camera_format.hpp"

namespace alight::drone_app::v4l2 {
namespace {

TEST(CameraFormat, MotionJpegFromAnotherEncoderIsDecodedToItsLuma) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("alight_mjpeg_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto jpeg_file = (dir / "frame.jpg").string();
  // A colour gradient as a USB camera's MJPEG is: 4:2:2, with Pillow's own luma for comparison.
  const std::string out = testing::python_reads(
      "import sys\n"
      "from PIL import Image\n"
      "im = Image.new('RGB', (64, 48))\n"
      "im.putdata([(x * 4, y * 5, 255 - x * 4) for y in range(48) for x in range(64)])\n"
      "im.save(sys.argv[1], quality=95, subsampling=1)\n"
      "sys.stdout.buffer.write(bytes(im.convert('L').getdata()))\n",
      jpeg_file);
  ASSERT_EQ(out.size(), 64u * 48u) << out;
  std::ifstream in(jpeg_file, std::ios::binary);
  const std::vector<uint8_t> jpeg((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  GrayConverter c({PixelFormat::kMjpeg, 64, 48, 0});
  std::vector<uint8_t> gray;
  ASSERT_TRUE(c.convert(jpeg, gray));
  ASSERT_EQ(gray.size(), out.size());
  int worst = 0;
  for (size_t i = 0; i < gray.size(); ++i)
    worst = std::max(worst, std::abs(gray[i] - static_cast<int>(static_cast<uint8_t>(out[i]))));
  EXPECT_LE(worst, 6);  // JPEG's loss at quality 95, and rounding in the two conversions
  // Of another size than the driver said, or cut short: refused.
  GrayConverter other({PixelFormat::kMjpeg, 32, 48, 0});
  EXPECT_FALSE(other.convert(jpeg, gray));
  EXPECT_FALSE(c.convert(std::span(jpeg).first(jpeg.size() / 2), gray));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace alight::drone_app::v4l2
