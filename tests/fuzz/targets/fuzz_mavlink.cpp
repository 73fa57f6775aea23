// libFuzzer target: the MAVLink 2 stream parser and message decoder, fed arbitrary bytes in
// arbitrary splits, with and without a signing key. Beyond "no crash, no sanitizer report": a
// frame handed on is of a known message at its full length, its message reads, and that
// message written again and parsed gives itself back.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "protocol/mavlink/frame.hpp"
#include "protocol/mavlink/messages.hpp"

namespace {

using namespace alight::protocol::mavlink;

void check(bool ok) {
  if (!ok) std::abort();
}

void on_frame(const Frame& f) {
  const auto d = definition(f.message_id);
  check(d.has_value());
  check(f.payload.size() == d->length);
  const auto m = message_of(f);
  check(m.has_value());
  std::vector<uint8_t> again;
  append_message(*m, f.sequence, f.system_id, f.component_id, again);
  Parser p(definition);
  int n = 0;
  p.feed(again, [&](const Frame& g) {
    ++n;
    check(message_of(g) == m);
  });
  check(n == 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  // The first byte: the chunk size (1..127, or all at once); its top bit, a signing key.
  const size_t chunk = (data[0] & 0x7f) == 0 ? size : (data[0] & 0x7f);
  std::optional<SigningKey> key;
  if (data[0] & 0x80) {
    key.emplace();
    key->secret.fill(data[1]);
  }
  std::span<const uint8_t> rest(data + 2, size - 2);
  Parser parser(definition, key);
  while (!rest.empty()) {
    const auto in = rest.first(std::min(chunk, rest.size()));
    rest = rest.subspan(in.size());
    parser.feed(in, on_frame);
  }
  return 0;
}
