#include "sim/plane_sampler.hpp"

#include <algorithm>
#include <cmath>

namespace alight::sim {

PlaneTexture::PlaneTexture(const cv::Mat& image, double half)
    : half_width_m(static_cast<float>(half)), metres_per_texel(2 * half / image.cols) {
  CV_Assert(image.type() == CV_8UC1 && image.rows == image.cols && image.cols >= 2);
  cv::copyMakeBorder(image, padded, 1, 1, 1, 1, cv::BORDER_REPLICATE);
  quads.create(padded.rows - 1, padded.cols - 1, CV_32SC1);
  for (int v = 0; v < quads.rows; ++v) {
    const uint8_t* top = padded.ptr<uint8_t>(v);
    const uint8_t* bottom = padded.ptr<uint8_t>(v + 1);
    auto* out = quads.ptr<uint32_t>(v);
    for (int u = 0; u < quads.cols; ++u) {
      out[u] = top[u] | top[u + 1] << 8 | uint32_t{bottom[u]} << 16 | uint32_t{bottom[u + 1]} << 24;
    }
  }
}

RayGrid::RayGrid(const common::CameraModel& camera, int stride)
    : rows_(camera.height / stride), cols_(camera.width / stride), focal_px_(static_cast<float>(camera.fx / stride)) {
  // Grid pixel u covers camera pixels [stride u, stride u + stride): its centre is at
  // stride u + (stride - 1) / 2 in the camera's pixel-centre coordinates.
  const double shift = (stride - 1) / 2.0;
  x0_ = static_cast<float>((shift - camera.cx) / camera.fx);
  dx_ = static_cast<float>(stride / camera.fx);
  y0_ = static_cast<float>((shift - camera.cy) / camera.fy);
  dy_ = static_cast<float>(stride / camera.fy);
  if (!camera.has_distortion()) return;
  table_.create(rows_, cols_, CV_32FC2);
  for (int v = 0; v < rows_; ++v) {
    for (int u = 0; u < cols_; ++u) {
      const Eigen::Vector2d n = camera.undistort({stride * u + shift, stride * v + shift});
      table_.at<cv::Vec2f>(v, u) = {static_cast<float>(n.x()), static_cast<float>(n.y())};
    }
  }
}

void RayGrid::row(int v, int u0, int u1, float* __restrict__ xn, float* __restrict__ yn) const {
  if (table_.empty()) {
    const float y = y0_ + dy_ * static_cast<float>(v);
    for (int u = u0; u < u1; ++u) {
      xn[u - u0] = x0_ + dx_ * static_cast<float>(u);
      yn[u - u0] = y;
    }
    return;
  }
  const float* __restrict__ ray = table_.ptr<float>(v);
  for (int u = u0; u < u1; ++u) {
    xn[u - u0] = ray[2 * u];
    yn[u - u0] = ray[2 * u + 1];
  }
}

// Also built for AVX2, picked at load time where the processor has it: its first loop then
// takes 8 rays at a time instead of 4.
__attribute__((target_clones("avx2", "default"))) void sample_plane(
    const Eigen::Matrix3f& B, const float* __restrict__ xn, const float* __restrict__ yn, int n, const PlaneTexture& tex,
    float focal_px, float* __restrict__ value, float* __restrict__ coverage) {
  // In locals, so that the stores cannot be taken to change them.
  const float b00 = B(0, 0), b01 = B(0, 1), b02 = B(0, 2), b10 = B(1, 0), b11 = B(1, 1), b12 = B(1, 2);
  const float b20 = B(2, 0), b21 = B(2, 1), b22 = B(2, 2);
  const float half = tex.half_width_m;
  const float scale = static_cast<float>(1 / tex.metres_per_texel);
  // Texel centres at integers, plus one for the border; a ray just past the edge reads the
  // border.
  const float offset = half * scale + 0.5f;
  const float lowest = 0.5f, highest = static_cast<float>(tex.padded.cols) - 1.5f;
  const int32_t stride = tex.quads.cols;
  const auto* data = tex.quads.ptr<uint32_t>(0);
  // In blocks, so that the intermediate values stay on the stack and in the cache.
  constexpr int kBlock = 64;
  alignas(64) int32_t index[kBlock], wu[kBlock], wv[kBlock];
  for (int i0 = 0; i0 < n; i0 += kBlock) {
    const int m = std::min(kBlock, n - i0);
    // First where each ray lands, without a branch.
    for (int i = 0; i < m; ++i) {
      // M (x, y, 1) is the camera point of plane point (x, y, 0), so B (xn, yn, 1) = (x, y, 1) / z,
      // in front of the lens where its last component is positive.
      const float a = xn[i0 + i], b = yn[i0 + i];
      const float w = b20 * a + b21 * b + b22;
      const float x = (b00 * a + b01 * b + b02) / w;
      const float y = (b10 * a + b11 * b + b12) / w;
      // How much of the pixel the texture covers: its distance inside the edge in pixels (a
      // pixel spans z / f of the plane, seen square on), from 0 half a pixel outside to 1 half
      // a pixel inside. No jagged edge where the plate meets the floor.
      const float inside_px = (half - std::max(std::abs(x), std::abs(y))) * w * focal_px;
      const float c = std::clamp(inside_px + 0.5f, 0.f, 1.f);
      coverage[i0 + i] = w > 0 ? c : 0.f;
      const float tu = std::clamp(x * scale + offset, lowest, highest);
      const float tv = std::clamp(offset - y * scale, lowest, highest);
      // The texel and the weights of its neighbours, in 1/256 of a texel; a ray that misses
      // (a NaN clamps to the lowest) reads a valid texel all the same.
      const int32_t ju = static_cast<int32_t>(tu * 256), jv = static_cast<int32_t>(tv * 256);
      wu[i] = ju & 255;
      wv[i] = jv & 255;
      index[i] = (jv >> 8) * stride + (ju >> 8);
    }
    for (int i = 0; i < m; ++i) {
      const uint32_t q = data[index[i]];
      const int32_t p00 = q & 255, p01 = q >> 8 & 255, p10 = q >> 16 & 255, p11 = q >> 24;
      const int32_t top = (p00 << 8) + (p01 - p00) * wu[i];
      const int32_t bottom = (p10 << 8) + (p11 - p10) * wu[i];
      value[i0 + i] = static_cast<float>((top << 8) + (bottom - top) * wv[i]) * (1.f / 65536);
    }
  }
}

}  // namespace alight::sim
