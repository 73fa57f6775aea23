#include <gtest/gtest.h>

#include <random>

#include "protocol/codec.hpp"
#include "protocol/errors.hpp"
#include "protocol/frame.hpp"
#include "protocol/wire.hpp"
#include "random_messages.hpp"

namespace alight::protocol {
namespace {

// Everything a decoder said while being fed a stream in the given chunk sizes.
struct Outcome {
  std::vector<Message> messages;
  std::vector<uint32_t> sequences;
  std::vector<Errc> errors;  // in order, garbage runs included
};

Outcome feed_in_chunks(FrameDecoder& d, const std::vector<uint8_t>& stream, std::mt19937& rng, size_t max_chunk) {
  Outcome out;
  auto handle = [&](const DecodeResult& r) {
    if (r.status == DecodeStatus::kComplete) {
      Message m;
      EXPECT_FALSE(decode_message(d.frame(), m));
      out.messages.push_back(std::move(m));
      out.sequences.push_back(d.frame().header.sequence);
    } else if (r.status == DecodeStatus::kInvalid) {
      EXPECT_GT(r.skipped, 0u);
      out.errors.push_back(static_cast<Errc>(r.error.value()));
    }
  };
  size_t pos = 0;
  std::uniform_int_distribution<size_t> chunk(1, max_chunk);
  while (pos < stream.size()) {
    const size_t n = std::min(chunk(rng), stream.size() - pos);
    std::span<const uint8_t> in(stream.data() + pos, n);
    pos += n;
    while (true) {
      const auto r = d.feed(in);
      in = in.subspan(r.consumed);
      handle(r);
      if (r.status == DecodeStatus::kNeedMore && in.empty()) break;
    }
  }
  for (auto r = d.finish(); r.status != DecodeStatus::kNeedMore; r = d.finish()) handle(r);
  EXPECT_EQ(d.buffered(), 0u);
  return out;
}

std::vector<uint8_t> frames_of(const std::vector<Message>& ms, uint32_t first_seq = 0) {
  std::vector<uint8_t> s;
  for (size_t i = 0; i < ms.size(); ++i) encode_frame(ms[i], first_seq + static_cast<uint32_t>(i), s);
  return s;
}

TEST(FrameDecoder, OneByteAtATime) {
  testing::RandomMessages gen(3);
  std::vector<Message> ms;
  for (int i = 0; i < 30; ++i) ms.push_back(gen.any());
  FrameDecoder d;
  std::mt19937 rng(1);
  const auto out = feed_in_chunks(d, frames_of(ms), rng, 1);
  EXPECT_EQ(out.messages, ms);
  EXPECT_TRUE(out.errors.empty());
  EXPECT_EQ(d.buffered(), 0u);
}

TEST(FrameDecoder, RandomSplitsLoseNothing) {
  testing::RandomMessages gen(4);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Message> ms;
    for (int i = 0; i < 40; ++i) ms.push_back(gen.any());
    FrameDecoder d;
    std::mt19937 rng(trial);
    const auto out = feed_in_chunks(d, frames_of(ms), rng, 1 + trial * 700);
    EXPECT_EQ(out.messages, ms) << "trial " << trial;
    EXPECT_TRUE(out.errors.empty());
  }
}

TEST(FrameDecoder, GarbageBeforeAndBetweenFramesIsSkipped) {
  testing::RandomMessages gen(5);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<Message> ms;
  std::vector<uint8_t> stream;
  for (int i = 0; i < 50; ++i) {
    // Random garbage, sometimes containing the magic and bogus headers.
    const int n = std::uniform_int_distribution<int>(0, 300)(rng);
    for (int k = 0; k < n; ++k) stream.push_back(static_cast<uint8_t>(byte(rng)));
    if (i % 3 == 0) stream.insert(stream.end(), {kMagic0, kMagic1, 1, 2, 0, 0, 0xff, 0xff});
    ms.push_back(gen.any());
    encode_frame(ms.back(), static_cast<uint32_t>(i), stream);
  }
  for (size_t max_chunk : {size_t{1}, size_t{7}, size_t{4096}, size_t{1} << 20}) {
    FrameDecoder d;
    const auto out = feed_in_chunks(d, stream, rng, max_chunk);
    EXPECT_EQ(out.messages, ms) << "chunks up to " << max_chunk;
    EXPECT_FALSE(out.errors.empty());
    EXPECT_GT(d.stats().garbage_bytes, 0u);
    EXPECT_EQ(d.stats().frames, ms.size());
  }
}

// Feeds a whole stream at once and returns the first error, asserting the good frame after the
// bad one still arrives.
Outcome bad_then_good(const std::vector<uint8_t>& bad, FrameDecoder& d) {
  std::vector<uint8_t> stream = bad;
  encode_frame(Heartbeat{11, 22, 33}, 99, stream);
  std::mt19937 rng(0);
  auto out = feed_in_chunks(d, stream, rng, stream.size());
  EXPECT_EQ(out.messages.size(), 1u);
  if (!out.messages.empty()) {
    EXPECT_EQ(out.messages.back(), Message(Heartbeat{11, 22, 33}));
    EXPECT_EQ(out.sequences.back(), 99u);
  }
  EXPECT_FALSE(out.errors.empty());
  return out;
}

TEST(FrameDecoder, BadCrcIsRejectedAndTheNextFrameKept) {
  auto f = encode_frame(Command{5, CommandKind::kLand, "d"}, 1);
  f[kHeaderSize + 2] ^= 0x40;  // flip a payload bit
  FrameDecoder d;
  const auto out = bad_then_good(f, d);
  EXPECT_EQ(out.errors.front(), Errc::kBadCrc);
  EXPECT_EQ(d.stats().bad_crc, 1u);
}

TEST(FrameDecoder, CorruptHeaderIsAFalseStart) {
  auto f = encode_frame(Command{5, CommandKind::kLand, "d"}, 1);
  f[10] ^= 0x01;  // sequence bit: header check fails
  FrameDecoder d;
  const auto out = bad_then_good(f, d);
  EXPECT_EQ(out.errors.front(), Errc::kBadHeaderCheck);
}

std::vector<uint8_t> frame_with_header(uint8_t version, uint8_t flags, uint8_t reserved, uint32_t length) {
  std::vector<uint8_t> f(kHeaderSize);
  f[0] = kMagic0;
  f[1] = kMagic1;
  f[2] = version;
  f[3] = static_cast<uint8_t>(MessageType::kHeartbeat);
  f[4] = flags;
  f[5] = reserved;
  store_u32(f.data() + 6, length);
  store_u32(f.data() + 10, 0);
  store_u16(f.data() + 14, header_check({f.data(), 14}));
  f.resize(kHeaderSize + 24 + kCrcSize, 0);
  return f;
}

TEST(FrameDecoder, WrongVersionIsRejected) {
  FrameDecoder d;
  const auto out = bad_then_good(frame_with_header(kProtocolVersion + 1, 0, 0, 24), d);
  EXPECT_EQ(out.errors.front(), Errc::kUnsupportedVersion);
  EXPECT_EQ(d.stats().bad_version, 1u);
  // The link's decoder takes its own version only; a log's reader, the older ones too.
  FrameDecoder link;
  EXPECT_EQ(bad_then_good(frame_with_header(kProtocolVersion - 1, 0, 0, 24), link).errors.front(),
            Errc::kUnsupportedVersion);
  auto old = frame_with_header(kProtocolVersion - 1, 0, 0, 24);
  old.resize(kHeaderSize + 24, 0);
  old.resize(old.size() + kCrcSize);
  store_u32(old.data() + old.size() - kCrcSize, crc32c({old.data(), old.size() - kCrcSize}));
  FrameDecoder logs(kMaxPayload, kOldestReadableVersion);
  const auto r = logs.feed(old);
  ASSERT_EQ(r.status, DecodeStatus::kComplete);
  EXPECT_EQ(logs.frame().header.version, kProtocolVersion - 1);
}

TEST(FrameDecoder, UnknownFlagsAndReservedBitsAreRejected) {
  FrameDecoder d1;
  EXPECT_EQ(bad_then_good(frame_with_header(kProtocolVersion, 0x80, 0, 24), d1).errors.front(), Errc::kBadFlags);
  FrameDecoder d2;
  EXPECT_EQ(bad_then_good(frame_with_header(kProtocolVersion, 0, 1, 24), d2).errors.front(), Errc::kBadFlags);
}

TEST(FrameDecoder, OversizeLengthIsRejectedFromTheHeaderAlone) {
  FrameDecoder d(1024);
  // Only the header: the decoder must not wait for (or buffer) the announced megabytes.
  auto h = frame_with_header(kProtocolVersion, 0, 0, 1u << 30);
  h.resize(kHeaderSize);
  const auto r = d.feed(h);
  EXPECT_EQ(r.status, DecodeStatus::kInvalid);
  EXPECT_EQ(r.error, Errc::kOversize);
  FrameDecoder d2(1024);
  EXPECT_EQ(bad_then_good(frame_with_header(kProtocolVersion, 0, 0, 1025), d2).errors.front(), Errc::kOversize);
}

TEST(FrameDecoder, MaximumSizeFrameFitsAndOneMoreByteDoesNot) {
  FrameDecoder d(1000);
  std::vector<uint8_t> payload(1000, 0x5a), stream;
  append_frame(99, 1, payload, stream);
  const auto r = d.feed(stream);
  ASSERT_EQ(r.status, DecodeStatus::kComplete);
  EXPECT_EQ(d.frame().payload.size(), 1000u);
  // An unknown type still frames fine; decoding the message is what rejects it.
  Message m;
  EXPECT_EQ(decode_message(d.frame(), m), Errc::kUnknownType);
  payload.push_back(0);
  stream.clear();
  append_frame(99, 2, payload, stream);
  EXPECT_EQ(d.feed(stream).error, Errc::kOversize);
}

TEST(FrameDecoder, TruncatedFrameWaitsThenResyncsOnTheNextOne) {
  // A frame cut short (a peer that died mid-frame, a log cut at a byte) followed by a whole
  // frame: the cut one ends in a CRC mismatch or a false start, the whole one is decoded.
  for (size_t cut : {size_t{3}, size_t{15}, size_t{17}, size_t{40}}) {
    auto f = encode_frame(Telemetry{}, 1);
    f.resize(cut);
    FrameDecoder d;
    const auto out = bad_then_good(f, d);
    EXPECT_FALSE(out.errors.empty()) << cut;
  }
  // Cut alone: need-more while the input may go on; at its end, a truncated frame.
  auto f = encode_frame(Telemetry{}, 1);
  f.pop_back();
  FrameDecoder d;
  const auto r = d.feed(f);
  EXPECT_EQ(r.status, DecodeStatus::kNeedMore);
  EXPECT_EQ(r.consumed, f.size());
  EXPECT_EQ(d.finish().error, Errc::kTruncatedFrame);
  EXPECT_EQ(d.stats().truncated, 1u);
}

TEST(FrameDecoder, AuthTrailerIsFramedAndExposed) {
  std::vector<uint8_t> payload = {1, 2, 3}, trailer(kAuthTrailerSize, 0xee), stream;
  append_frame(static_cast<uint8_t>(MessageType::kHeartbeat), 3, payload, stream, kFlagAuthTrailer, trailer);
  FrameDecoder d;
  ASSERT_EQ(d.feed(stream).status, DecodeStatus::kComplete);
  EXPECT_EQ(d.frame().payload.size(), 3u);
  EXPECT_EQ(d.frame().trailer.size(), kAuthTrailerSize);
  EXPECT_EQ(d.frame().trailer[0], 0xee);
}

TEST(FrameDecoder, LargeImagesInSmallChunks) {
  testing::RandomMessages gen(8);
  std::vector<Message> ms;
  for (int i = 0; i < 5; ++i) {
    auto img = gen.image(640);
    ms.push_back(img);
  }
  FrameDecoder d;
  std::mt19937 rng(2);
  const auto out = feed_in_chunks(d, frames_of(ms), rng, 1500);
  EXPECT_EQ(out.messages, ms);
}

// A connection costs what its frames need: an idle or chatty one keeps a small buffer, and
// only a header (its check word right) that announces a large frame grows it, to twice that
// frame (room to read the next one behind it).
TEST(FrameDecoder, TheBufferGrowsOnlyToWhatAHeaderAnnounces) {
  FrameDecoder d;
  const size_t initial = d.capacity();
  EXPECT_LE(initial, 16u * 1024);
  std::vector<uint8_t> small;
  append_frame(1, 0, std::vector<uint8_t>(100, 1), small);
  for (int i = 0; i < 100; ++i) {
    const auto r = d.feed(small);
    EXPECT_EQ(r.status, DecodeStatus::kComplete);
  }
  EXPECT_EQ(d.capacity(), initial);
  std::vector<uint8_t> big;
  append_frame(3, 1, std::vector<uint8_t>(320 * 240, 2), big);
  std::span<const uint8_t> in(big);
  DecodeResult r;
  while (!in.empty()) {
    r = d.feed(in.first(std::min<size_t>(in.size(), 4096)));
    in = in.subspan(r.consumed);
    if (r.status == DecodeStatus::kComplete) break;
  }
  EXPECT_EQ(r.status, DecodeStatus::kComplete);
  EXPECT_EQ(d.frame().payload.size(), 320u * 240);
  EXPECT_EQ(d.capacity(), 2 * big.size());
}

// A header whose check word is right but whose frame is not, every 16 bytes, each announcing
// a large frame: before, every one of them cost a CRC over the whole frame it announced (a
// 512 KiB log took 2.4 s to read, 2 MiB ones did not finish). The work is now bounded by a
// small multiple of the input, and the good frame after them is still found.
TEST(FrameDecoder, CraftedFalseStartsCostWorkLinearInTheInput) {
  std::vector<uint8_t> stream;
  constexpr uint32_t kAnnounced = 256 * 1024;
  for (uint32_t i = 0; i < 32 * 1024; ++i) {  // 512 KiB of false starts
    uint8_t h[kHeaderSize];
    write_header(h, 0x21, 0, kAnnounced, i);
    stream.insert(stream.end(), h, h + kHeaderSize);
  }
  const size_t crafted = stream.size();
  stream.resize(crafted + kAnnounced, 0x55);  // so that each announced frame is all there
  const auto good = encode_frame(testing::RandomMessages(7).hello(), 99);
  stream.insert(stream.end(), good.begin(), good.end());

  FrameDecoder d;
  std::span<const uint8_t> in(stream);
  std::vector<uint32_t> sequences;
  size_t bad_crc = 0;
  for (int guard = 0; guard < 10'000'000; ++guard) {
    const auto r = d.feed(in.first(std::min<size_t>(in.size(), 64 * 1024)));
    in = in.subspan(r.consumed);
    if (r.status == DecodeStatus::kComplete) sequences.push_back(d.frame().header.sequence);
    if (r.status == DecodeStatus::kInvalid && r.error == make_error_code(Errc::kBadCrc)) ++bad_crc;
    if (r.status == DecodeStatus::kNeedMore && in.empty()) break;
  }
  EXPECT_EQ(bad_crc, 32u * 1024);
  EXPECT_EQ(sequences, std::vector<uint32_t>{99});
  std::printf("%zu bytes in: %llu through the CRC, %llu moved\n", stream.size(),
              static_cast<unsigned long long>(d.stats().crc_bytes),
              static_cast<unsigned long long>(d.stats().moved_bytes));
  EXPECT_LT(d.stats().crc_bytes, 12 * stream.size());
  EXPECT_LT(d.stats().moved_bytes, 2 * stream.size());
}

}  // namespace
}  // namespace alight::protocol
