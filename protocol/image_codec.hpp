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

 private:
  void* handle_;
};

// The luma bytes of a UYVY (U0 Y0 V0 Y1) image.
void uyvy_to_gray(std::span<const uint8_t> uyvy, std::vector<uint8_t>& gray);

}  // namespace alight::protocol
