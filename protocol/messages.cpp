#include "protocol/messages.hpp"

namespace alight::protocol {

bool ImageFrame::operator==(const ImageFrame& o) const {
  return capture_time_ns == o.capture_time_ns && frame_seq == o.frame_seq && width == o.width &&
         height == o.height && format == o.format && pose_valid == o.pose_valid &&
         altitude_valid == o.altitude_valid && p_world_body == o.p_world_body &&
         q_world_body.coeffs() == o.q_world_body.coeffs() && v_world_body == o.v_world_body &&
         altitude_m == o.altitude_m && pixels == o.pixels &&
         target_pose_valid == o.target_pose_valid && p_world_target == o.p_world_target &&
         q_world_target.coeffs() == o.q_world_target.coeffs();
}

MessageType type_of(const Message& m) {
  return std::visit(
      [](const auto& v) -> MessageType {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, Hello>) return MessageType::kHello;
        else if constexpr (std::is_same_v<T, Heartbeat>) return MessageType::kHeartbeat;
        else if constexpr (std::is_same_v<T, ImageFrame>) return MessageType::kImageFrame;
        else if constexpr (std::is_same_v<T, TargetState>) return MessageType::kTargetState;
        else if constexpr (std::is_same_v<T, Telemetry>) return MessageType::kTelemetry;
        else if constexpr (std::is_same_v<T, Command>) return MessageType::kCommand;
        else return MessageType::kCommandAck;
      },
      m);
}

const char* name_of(MessageType t) {
  switch (t) {
    case MessageType::kHello: return "Hello";
    case MessageType::kHeartbeat: return "Heartbeat";
    case MessageType::kImageFrame: return "ImageFrame";
    case MessageType::kTargetState: return "TargetState";
    case MessageType::kTelemetry: return "Telemetry";
    case MessageType::kCommand: return "Command";
    case MessageType::kCommandAck: return "CommandAck";
  }
  return "unknown";
}

}  // namespace alight::protocol
