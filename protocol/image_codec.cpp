#include "protocol/image_codec.hpp"

#include <turbojpeg.h>

#include <new>
#include <stdexcept>

#include "protocol/errors.hpp"

namespace alight::protocol {

namespace {
// Checked before the TurboJPEG handle exists: a constructor that throws runs no destructor.
int checked_quality(int q) {
  if (q < 1 || q > 100) throw std::invalid_argument("JPEG quality must be in [1, 100]");
  return q;
}
}  // namespace

JpegEncoder::JpegEncoder(int quality) : handle_(nullptr), quality_(checked_quality(quality)) {
  handle_ = tjInitCompress();
  if (handle_ == nullptr) throw std::runtime_error("tjInitCompress failed");
}

JpegEncoder::~JpegEncoder() { tjDestroy(static_cast<tjhandle>(handle_)); }

std::error_code JpegEncoder::encode_gray(std::span<const uint8_t> gray, int width, int height,
                                         std::vector<uint8_t>& out) {
  if (width <= 0 || height <= 0 || gray.size() != static_cast<size_t>(width) * height) {
    return Errc::kBadImage;
  }
  // Compress into a buffer we own, sized by TurboJPEG's worst-case bound, so no memory is
  // handed across the library boundary.
  const unsigned long bound = tjBufSize(width, height, TJSAMP_GRAY);
  out.resize(bound);
  unsigned char* dst = out.data();
  unsigned long size = bound;
  if (tjCompress2(static_cast<tjhandle>(handle_), gray.data(), width, width, height, TJPF_GRAY, &dst,
                  &size, TJSAMP_GRAY, quality_, TJFLAG_NOREALLOC | TJFLAG_FASTDCT) != 0) {
    return Errc::kBadImage;
  }
  out.resize(size);
  return {};
}

ImageDecoder::ImageDecoder() : handle_(tjInitDecompress()) {
  if (handle_ == nullptr) throw std::runtime_error("tjInitDecompress failed");
}

ImageDecoder::~ImageDecoder() { tjDestroy(static_cast<tjhandle>(handle_)); }

bool luma_to_gray(std::span<const uint8_t> src, int width, int height, size_t bytes_per_line,
                  size_t first, size_t step, std::span<uint8_t> gray) {
  if (width <= 0 || height <= 0 || step == 0) return false;
  const size_t w = static_cast<size_t>(width), h = static_cast<size_t>(height);
  const size_t row_end = first + (w - 1) * step + 1;  // a row's last luma byte, plus one
  if (bytes_per_line < row_end || src.size() < (h - 1) * bytes_per_line + row_end ||
      gray.size() < w * h) {
    return false;
  }
  for (size_t y = 0; y < h; ++y) {
    const uint8_t* row = src.data() + y * bytes_per_line + first;
    uint8_t* out = gray.data() + y * w;
    for (size_t x = 0; x < w; ++x) out[x] = row[x * step];
  }
  return true;
}

std::error_code ImageDecoder::to_gray(const ImageFrame& frame, std::vector<uint8_t>& out) {
  const size_t area = size_t{frame.width} * frame.height;
  switch (frame.format) {
    case PixelFormat::kGray8:
      if (frame.pixels.size() != area) return Errc::kBadImage;
      out.assign(frame.pixels.begin(), frame.pixels.end());
      return {};
    case PixelFormat::kUyvy:
      if (frame.pixels.size() != 2 * area) return Errc::kBadImage;
      out.resize(area);
      // U0 Y0 V0 Y1: the luma every second byte from the second.
      if (!luma_to_gray(frame.pixels, frame.width, frame.height, 2 * size_t{frame.width}, 1, 2,
                        out))
        return Errc::kBadImage;
      return {};
    case PixelFormat::kJpeg:
      return jpeg_to_gray(frame.pixels, frame.width, frame.height, out);
  }
  return Errc::kBadImage;
}

std::error_code ImageDecoder::jpeg_to_gray(std::span<const uint8_t> jpeg, int width, int height,
                                           std::vector<uint8_t>& out) {
  auto* h = static_cast<tjhandle>(handle_);
  int w = 0, ht = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h, jpeg.data(), jpeg.size(), &w, &ht, &subsamp, &colorspace) != 0) {
    return Errc::kCorruptJpeg;
  }
  if (w != width || ht != height) return Errc::kCorruptJpeg;
  out.resize(static_cast<size_t>(w) * static_cast<size_t>(ht));
  // STOPONWARNING: truncated or damaged entropy data is a warning to libjpeg (it fills the
  // rest grey); for us it is a rejected frame. LIMITSCANS: a progressive JPEG of thousands
  // of scans would cost seconds of CPU for one small frame; it is refused instead.
  if (tjDecompress2(h, jpeg.data(), jpeg.size(), out.data(), w, w, ht, TJPF_GRAY,
                    TJFLAG_STOPONWARNING | TJFLAG_FASTDCT | TJFLAG_LIMITSCANS) != 0) {
    return Errc::kCorruptJpeg;
  }
  return {};
}

}  // namespace alight::protocol
