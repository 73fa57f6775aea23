// libFuzzer target: the frame decoder and every message decoder, fed arbitrary bytes in
// arbitrary splits. Beyond "no crash, no sanitizer report", it checks the decoder's contract:
// it never takes more bytes than offered, never buffers more than one maximum frame, always
// makes progress, and every payload it accepts re-encodes to the very same bytes.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "protocol/codec.hpp"
#include "protocol/frame.hpp"

namespace {

using namespace alight::protocol;

constexpr uint32_t kFuzzMaxPayload = 64 * 1024;

void check(bool ok) {
  if (!ok) std::abort();
}

void on_frame(const FrameView& f) {
  Message m;
  if (decode_message(f, m)) return;
  std::vector<uint8_t> again;
  encode_payload(m, again);
  check(again.size() == f.payload.size());
  check(std::memcmp(again.data(), f.payload.data(), again.size()) == 0);
  check(static_cast<uint8_t>(type_of(m)) == f.header.type);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  // The first byte picks the chunk size the stream is fed in: 1..256 bytes, or all at once.
  const size_t chunk = data[0] == 0 ? size : data[0];
  std::span<const uint8_t> rest(data + 1, size - 1);
  FrameDecoder decoder(kFuzzMaxPayload);
  const size_t capacity = kHeaderSize + kFuzzMaxPayload + kAuthTrailerSize + kCrcSize;
  while (!rest.empty()) {
    std::span<const uint8_t> in = rest.first(std::min(chunk, rest.size()));
    rest = rest.subspan(in.size());
    for (int guard = 0;; ++guard) {
      check(guard < 1'000'000);
      const DecodeResult r = decoder.feed(in);
      check(r.consumed <= in.size());
      check(decoder.buffered() <= capacity);
      check(decoder.capacity() <= decoder.max_capacity());
      in = in.subspan(r.consumed);
      if (r.status == DecodeStatus::kComplete) on_frame(decoder.frame());
      if (r.status == DecodeStatus::kInvalid) check(r.skipped > 0 && r.error);
      if (r.status == DecodeStatus::kNeedMore && in.empty()) break;
    }
  }
  for (int guard = 0;; ++guard) {
    check(guard < 1'000'000);
    const DecodeResult r = decoder.finish();
    if (r.status == DecodeStatus::kComplete) on_frame(decoder.frame());
    if (r.status == DecodeStatus::kNeedMore) break;
  }
  check(decoder.buffered() == 0);
  return 0;
}
