#pragma once

#include <cstdint>
#include <vector>

#include "common/clock.hpp"
#include "protocol/image_codec.hpp"
#include "protocol/messages.hpp"

namespace alight::ground_station {

// Turns one ImageFrame into its TargetState answer, with no sockets or threads inside.
// This is the first stage of the ground pipeline: it decodes the pixels (any format) and
// times it. The detector and the estimator (their own issues) extend it; until then every
// answer says detected = false and filter_valid = false.
class FrameHandler {
 public:
  explicit FrameHandler(const common::Clock& clock) : clock_(clock) {}

  protocol::TargetState handle(const protocol::ImageFrame& frame);

  uint64_t frames() const { return frames_; }
  uint64_t undecodable() const { return undecodable_; }
  const std::vector<uint8_t>& last_gray() const { return gray_; }

 private:
  const common::Clock& clock_;
  protocol::ImageDecoder decoder_;
  std::vector<uint8_t> gray_;
  uint64_t frames_ = 0;
  uint64_t undecodable_ = 0;
};

}  // namespace alight::ground_station
