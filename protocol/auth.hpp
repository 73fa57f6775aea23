#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "protocol/frame.hpp"

// Message signing on the drone-ground link, in the spirit of MAVLink 2's: a pre-shared 32-byte
// key, and on every frame the 24-byte trailer the frame format reserves (flag bit 0):
//
//   offset size  field
//   0      8     counter (u64, little-endian): strictly increasing per connection and direction
//   8      16    tag: keyed BLAKE2b-128 (libsodium) of the context, the frame's 16 header bytes,
//                its payload and the counter
//
// The context is the sender's role and the receiver's session nonce (16 random bytes in its
// Hello), so a frame cannot be replayed to the other side, nor into another connection, and
// within one connection the counter refuses a repeat. Hellos, and heartbeats sent before the
// peer's Hello arrived, are signed with an all-zero nonce; they carry no command, and since
// they verify on any connection, they prove nothing: a peer has proved the key on a
// connection once a frame of it verifies under the nonce this side sent there.
namespace alight::protocol::auth {

inline constexpr size_t kKeySize = 32;
inline constexpr size_t kTagSize = 16;
inline constexpr size_t kNonceSize = 16;
static_assert(8 + kTagSize == kAuthTrailerSize);

using Key = std::array<uint8_t, kKeySize>;
using Nonce = std::array<uint8_t, kNonceSize>;

// A new random key in a new file of mode 0600; an existing file is not replaced. Empty on
// success, else why not.
std::string create_key_file(const std::string& path);
// Reads a key file; refuses one that group or others may read, or of the wrong size.
std::string load_key_file(const std::string& path, Key& out);
Nonce random_nonce();

// What every program does with --key at start-up: the key, or ConfigError saying why not.
// With no file the link is unsigned, which is allowed only where nobody else can reach it: on
// loopback (address, the one listened on or connected to, in 127.0.0.0/8 or ::1), or with
// --insecure (insecure true), and then with a loud warning; anywhere else it is a ConfigError.
std::optional<Key> key_from_options(const std::string& key_file, bool insecure, const std::string& address);

struct Context {
  uint8_t sender_role = 0;  // protocol::Role of the sender
  Nonce receiver_nonce{};
};

// The trailer for a frame whose header bytes and payload are given.
std::array<uint8_t, kAuthTrailerSize> make_trailer(const Key& key, const Context& c, std::span<const uint8_t, kHeaderSize> header,
                                                   std::span<const uint8_t> payload, uint64_t counter);

// One whole signed frame of type/sequence/payload, appended to out.
void append_signed_frame(const Key& key, const Context& c, uint8_t type, uint32_t sequence,
                         std::span<const uint8_t> payload, uint64_t counter, std::vector<uint8_t>& out);

enum class Verdict { kOk, kUnsigned, kBadTag, kReplayed };
const char* name_of(Verdict v);

// Checks a decoded frame against the key, for the given contexts (the first that matches
// wins, and its index goes to *matched), and the replay window: the counter must exceed
// last_counter, which an accepted frame advances.
Verdict verify(const Key& key, std::span<const Context> contexts, const FrameView& f, uint64_t& last_counter,
               size_t* matched = nullptr);

}  // namespace alight::protocol::auth
