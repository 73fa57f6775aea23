#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "protocol/errors.hpp"
#include "protocol/image_codec.hpp"

namespace alight::protocol {
namespace {

std::vector<uint8_t> test_image(int w, int h) {
  std::vector<uint8_t> img(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // Smooth gradient plus a hard-edged square, like a marker on a floor.
      const bool square = x > w / 4 && x < w / 2 && y > h / 4 && y < h / 2;
      img[static_cast<size_t>(y) * w + x] = square ? 20 : static_cast<uint8_t>(100 + (x + y) % 100);
    }
  }
  return img;
}

ImageFrame jpeg_frame(int w, int h, int quality = 90) {
  JpegEncoder enc(quality);
  ImageFrame f;
  f.width = static_cast<uint16_t>(w);
  f.height = static_cast<uint16_t>(h);
  f.format = PixelFormat::kJpeg;
  EXPECT_FALSE(enc.encode_gray(test_image(w, h), w, h, f.pixels));
  return f;
}

TEST(ImageCodec, JpegRoundTripIsClose) {
  const int w = 320, h = 240;
  const auto src = test_image(w, h);
  const ImageFrame f = jpeg_frame(w, h);
  EXPECT_LT(f.pixels.size(), src.size() / 2);  // it compresses
  ImageDecoder dec;
  std::vector<uint8_t> gray;
  ASSERT_FALSE(dec.to_gray(f, gray));
  ASSERT_EQ(gray.size(), src.size());
  double err = 0;
  for (size_t i = 0; i < src.size(); ++i) err += std::abs(int(gray[i]) - int(src[i]));
  EXPECT_LT(err / static_cast<double>(src.size()), 3.0);
}

TEST(ImageCodec, Gray8AndUyvyPaths) {
  ImageDecoder dec;
  ImageFrame g;
  g.width = 4;
  g.height = 1;
  g.format = PixelFormat::kGray8;
  g.pixels = {1, 2, 3, 4};
  std::vector<uint8_t> out;
  ASSERT_FALSE(dec.to_gray(g, out));
  EXPECT_EQ(out, g.pixels);
  ImageFrame u = g;
  u.format = PixelFormat::kUyvy;
  u.pixels = {128, 1, 128, 2, 128, 3, 128, 4};
  ASSERT_FALSE(dec.to_gray(u, out));
  EXPECT_EQ(out, (std::vector<uint8_t>{1, 2, 3, 4}));
  u.pixels.pop_back();
  EXPECT_EQ(dec.to_gray(u, out), Errc::kBadImage);
}

TEST(ImageCodec, CorruptJpegIsARejectedFrameNotACrash) {
  ImageDecoder dec;
  std::vector<uint8_t> out;
  const ImageFrame good = jpeg_frame(64, 48);
  // Truncated at many points.
  for (size_t cut = 4; cut < good.pixels.size(); cut += 37) {
    ImageFrame f = good;
    f.pixels.resize(cut);
    EXPECT_EQ(dec.to_gray(f, out), Errc::kCorruptJpeg) << "cut at " << cut;
  }
  // Random bytes.
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    ImageFrame f = good;
    for (int k = 0; k < 8; ++k) f.pixels[rng() % f.pixels.size()] = static_cast<uint8_t>(rng());
    // Flipped bytes may happen to decode (JPEG has no checksum); it must never crash, and a
    // success must give an image of the announced size.
    if (!dec.to_gray(f, out)) {
      EXPECT_EQ(out.size(), 64u * 48u);
    }
  }
  ImageFrame junk = good;
  junk.pixels.assign(500, 0x42);
  EXPECT_EQ(dec.to_gray(junk, out), Errc::kCorruptJpeg);
}

TEST(ImageCodec, JpegOfAnotherSizeThanAnnouncedIsRejected) {
  ImageDecoder dec;
  std::vector<uint8_t> out;
  ImageFrame f = jpeg_frame(64, 48);
  f.width = 32;
  EXPECT_EQ(dec.to_gray(f, out), Errc::kCorruptJpeg);
}

TEST(ImageCodec, EncoderRejectsInconsistentInput) {
  JpegEncoder enc;
  std::vector<uint8_t> out;
  EXPECT_EQ(enc.encode_gray(std::vector<uint8_t>(10), 4, 4, out), Errc::kBadImage);
  EXPECT_THROW(JpegEncoder(0), std::invalid_argument);
}

}  // namespace
}  // namespace alight::protocol
