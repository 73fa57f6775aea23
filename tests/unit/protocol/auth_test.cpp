#include "protocol/auth.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "protocol/codec.hpp"

namespace alight::protocol::auth {
namespace {

Key key_of(uint8_t b) {
  Key k;
  k.fill(b);
  return k;
}

// A signed Command frame, decoded back into a FrameView over `bytes`.
struct Signed {
  explicit Signed(std::vector<uint8_t> b) : bytes(std::move(b)) {}
  std::vector<uint8_t> bytes;
  FrameDecoder dec;
  FrameView view() {
    const auto r = dec.feed(bytes);
    EXPECT_EQ(r.status, DecodeStatus::kComplete);
    return dec.frame();
  }
};

std::vector<uint8_t> command_frame(const Key& k, const Context& c, uint64_t counter, uint32_t seq = 1) {
  std::vector<uint8_t> payload;
  encode_payload(Command{7, CommandKind::kKill, "ardrone2-01"}, payload);
  std::vector<uint8_t> out;
  append_signed_frame(k, c, static_cast<uint8_t>(MessageType::kCommand), seq, payload, counter, out);
  return out;
}

const Context kGround{static_cast<uint8_t>(Role::kGroundStation), Nonce{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}};

TEST(LinkAuth, ASignedFrameVerifiesOnceAndDecodes) {
  Signed s{command_frame(key_of(7), kGround, 5)};
  const auto f = s.view();
  EXPECT_TRUE(f.header.flags & kFlagAuthTrailer);
  uint64_t last = 0;
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), f, last), Verdict::kOk);
  EXPECT_EQ(last, 5u);
  Message m;
  ASSERT_FALSE(decode_message(f, m));
  EXPECT_EQ(std::get<Command>(m).kind, CommandKind::kKill);
  // The same frame again: a replay.
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), f, last), Verdict::kReplayed);
  // An older counter, correctly signed: also refused.
  Signed older{command_frame(key_of(7), kGround, 4)};
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), older.view(), last), Verdict::kReplayed);
  EXPECT_EQ(last, 5u);
}

// The counter is the trailer's first 8 bytes, little-endian, all 64 bits of it.
TEST(LinkAuth, TheCounterTravelsLittleEndianInTheTrailer) {
  constexpr uint64_t kCounter = 0x0102030405060708ull;
  Signed s{command_frame(key_of(7), kGround, kCounter)};
  const auto f = s.view();
  ASSERT_EQ(f.trailer.size(), kAuthTrailerSize);
  EXPECT_EQ(std::vector<uint8_t>(f.trailer.begin(), f.trailer.begin() + 8),
            (std::vector<uint8_t>{8, 7, 6, 5, 4, 3, 2, 1}));
  uint64_t last = 0;
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), f, last), Verdict::kOk);
  EXPECT_EQ(last, kCounter);
}

TEST(LinkAuth, ForgeriesAreRefused) {
  uint64_t last = 0;
  // Another key.
  Signed other{command_frame(key_of(8), kGround, 1)};
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), other.view(), last), Verdict::kBadTag);
  // Another session (nonce) or another sender role: a capture from elsewhere.
  Context elsewhere = kGround;
  elsewhere.receiver_nonce[0] ^= 1;
  Signed s1{command_frame(key_of(7), elsewhere, 1)};
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), s1.view(), last), Verdict::kBadTag);
  Context drone = kGround;
  drone.sender_role = static_cast<uint8_t>(Role::kDrone);
  Signed s2{command_frame(key_of(7), drone, 1)};
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), s2.view(), last), Verdict::kBadTag);
  // One bit of the payload, of the header's sequence, or of the counter flipped (the CRC redone
  // by the forger, so the frame still decodes).
  for (const size_t at : {kHeaderSize + 3, size_t{10}, kHeaderSize + 12}) {
    Signed s{command_frame(key_of(7), kGround, 9)};
    FrameView f = s.view();
    std::vector<uint8_t> payload(f.payload.begin(), f.payload.end());
    std::vector<uint8_t> trailer(f.trailer.begin(), f.trailer.end());
    if (at >= kHeaderSize) {
      const size_t i = at - kHeaderSize;
      (i < payload.size() ? payload[i] : trailer[i - payload.size()]) ^= 0x04;
    } else {
      f.header.sequence ^= 0x04;
    }
    f.payload = payload;
    f.trailer = trailer;
    EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), f, last), Verdict::kBadTag) << "flip at " << at;
  }
  EXPECT_EQ(last, 0u) << "nothing forged advanced the window";
  // Unsigned.
  Signed plain{encode_frame(Command{1, CommandKind::kLand, ""}, 1)};
  EXPECT_EQ(verify(key_of(7), std::span(&kGround, 1), plain.view(), last), Verdict::kUnsigned);
}

TEST(LinkAuth, KeyFilesAreMadePrivateAndCheckedOnLoad) {
  const auto dir = std::filesystem::temp_directory_path() / ("alight_key_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "link.key").string();
  ASSERT_EQ(create_key_file(path), "");
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(st.st_size, 32);
  EXPECT_NE(create_key_file(path).find("File exists"), std::string::npos) << "a key is never replaced";
  Key k{};
  EXPECT_EQ(load_key_file(path, k), "");
  Key again{};
  const std::string second = (dir / "second.key").string();
  ASSERT_EQ(create_key_file(second), "");
  ASSERT_EQ(load_key_file(second, again), "");
  EXPECT_NE(k, again) << "keys are random";
  ::chmod(path.c_str(), 0644);
  const auto why = load_key_file(path, k);
  EXPECT_NE(why.find("0644"), std::string::npos) << why;
  EXPECT_NE(why.find("chmod 600"), std::string::npos) << why;
  const std::string short_key = (dir / "short.key").string();
  std::ofstream(short_key) << "too short";
  ::chmod(short_key.c_str(), 0600);
  EXPECT_NE(load_key_file(short_key, k).find("a key is 32"), std::string::npos);
  EXPECT_NE(load_key_file((dir / "none.key").string(), k).find("none.key"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace alight::protocol::auth
