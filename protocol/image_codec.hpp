#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <system_error>
#include <vector>

#include "protocol/messages.hpp"

// Pixel paths of ImageFrame: JPEG compression on the drone, and every format back to GRAY8 on
// the ground (the detector works on grey levels). libjpeg-turbo's TurboJPEG API does the JPEG
// work; each codec object keeps its handle so the per-frame path does not re-create it.
namespace alight::protocol {

class JpegEncoder {
 public:
  explicit JpegEncoder(int quality = 85);
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  // Compresses a GRAY8 image (width*height bytes, rows packed) into out (replaced).
  std::error_code encode_gray(std::span<const uint8_t> gray, int width, int height,
                              std::vector<uint8_t>& out);
  int quality() const { return quality_; }

 private:
  void* handle_;
  int quality_;
};

class ImageDecoder {
 public:
  ImageDecoder();
  ~ImageDecoder();
  ImageDecoder(const ImageDecoder&) = delete;
  ImageDecoder& operator=(const ImageDecoder&) = delete;

  // The frame's pixels as GRAY8 (width*height bytes) in out. A JPEG whose header disagrees
  // with the frame's width and height, or whose data is corrupt, is Errc::kCorruptJpeg.
  std::error_code to_gray(const ImageFrame& frame, std::vector<uint8_t>& out);
  // A JPEG of width x height as GRAY8 in out; Errc::kCorruptJpeg as to_gray's.
  std::error_code jpeg_to_gray(std::span<const uint8_t> jpeg, int width, int height,
                               std::vector<uint8_t>& out);

 private:
  void* handle_;
};

// The luma of a YUV image whose luma bytes lie `step` apart from `first` in each of its rows,
// the rows bytes_per_line apart (a packed 4:2:2 image: step 2, first 0 or 1; the luma plane of
// a planar one: step 1): GRAY8, rows packed, into gray (width * height bytes). False, and
// nothing written, where src is too short for that or gray too small.
bool luma_to_gray(std::span<const uint8_t> src, int width, int height, size_t bytes_per_line,
                  size_t first, size_t step, std::span<uint8_t> gray);

}  // namespace alight::protocol
