#include "ground_station/frame_handler.hpp"

#include <spdlog/spdlog.h>

namespace alight::ground_station {

protocol::TargetState FrameHandler::handle(const protocol::ImageFrame& frame) {
  const auto t0 = clock_.now();
  ++frames_;
  protocol::TargetState answer;
  answer.capture_time_ns = frame.capture_time_ns;
  answer.frame_seq = frame.frame_seq;
  if (const auto ec = decoder_.to_gray(frame, gray_)) {
    ++undecodable_;
    spdlog::warn("frame {}: pixels not decodable: {}", frame.frame_seq, ec.message());
  }
  const auto t1 = clock_.now();
  answer.decode_ns = (t1 - t0).count();
  answer.total_ns = answer.decode_ns;
  return answer;
}

}  // namespace alight::ground_station
