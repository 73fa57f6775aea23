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

void uyvy_to_gray(std::span<const uint8_t> uyvy, std::vector<uint8_t>& gray) {
  gray.resize(uyvy.size() / 2);
  for (size_t i = 0; i < gray.size(); ++i) gray[i] = uyvy[2 * i + 1];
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
      uyvy_to_gray(frame.pixels, out);
      return {};
    case PixelFormat::kJpeg: {
      auto* h = static_cast<tjhandle>(handle_);
      int w = 0, ht = 0, subsamp = 0, colorspace = 0;
      if (tjDecompressHeader3(h, frame.pixels.data(), frame.pixels.size(), &w, &ht, &subsamp,
                              &colorspace) != 0) {
        return Errc::kCorruptJpeg;
      }
      if (w != frame.width || ht != frame.height) return Errc::kCorruptJpeg;
      out.resize(area);
      // STOPONWARNING: truncated or damaged entropy data is a warning to libjpeg (it fills the
      // rest grey); for us it is a rejected frame. LIMITSCANS: a progressive JPEG of thousands
      // of scans would cost seconds of CPU for one small frame; it is refused instead.
      if (tjDecompress2(h, frame.pixels.data(), frame.pixels.size(), out.data(), w, w, ht, TJPF_GRAY,
                        TJFLAG_STOPONWARNING | TJFLAG_FASTDCT | TJFLAG_LIMITSCANS) != 0) {
        return Errc::kCorruptJpeg;
      }
      return {};
    }
  }
  return Errc::kBadImage;
}

}  // namespace alight::protocol
