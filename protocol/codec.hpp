#pragma once

#include <cstdint>
#include <span>
#include <system_error>
#include <vector>

#include "protocol/frame.hpp"
#include "protocol/messages.hpp"

// One encode/decode pair a message. Payload layouts are in codec.cpp, field by
// field, in the order of the structs in messages.hpp.
namespace alight::protocol {

// The message's payload alone.
void encode_payload(const Message& m, std::vector<uint8_t>& out);

// Decodes a payload of the given type; on error `out` is left unchanged and the error (Errc)
// says why. Validates every field: enums in range, strings within their bounds, numbers finite,
// quaternions of unit norm, pixel counts consistent with the image size.
// `version`: the protocol version the payload was written in (a frame's header says).
std::error_code decode_payload(MessageType type, std::span<const uint8_t> payload, Message& out,
                               uint8_t version = kProtocolVersion);

// A whole frame around the message, appended to out.
void encode_frame(const Message& m, uint32_t sequence, std::vector<uint8_t>& out);
std::vector<uint8_t> encode_frame(const Message& m, uint32_t sequence);

// decode_payload for a frame the FrameDecoder completed, in the version of its header.
std::error_code decode_message(const FrameView& frame, Message& out);

}  // namespace alight::protocol
