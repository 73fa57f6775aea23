#include "protocol/auth.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/ip/address.hpp>
#include <cerrno>
#include <cstring>

#include "common/params.hpp"
#include "protocol/wire.hpp"

namespace alight::protocol::auth {
namespace {

bool sodium_ready() {
  static const bool ok = sodium_init() >= 0;
  return ok;
}

std::array<uint8_t, kTagSize> tag(const Key& key, const Context& c, std::span<const uint8_t, kHeaderSize> header,
                                  std::span<const uint8_t> payload, uint64_t counter) {
  sodium_ready();
  crypto_generichash_blake2b_state st;
  crypto_generichash_blake2b_init(&st, key.data(), key.size(), kTagSize);
  crypto_generichash_blake2b_update(&st, &c.sender_role, 1);
  crypto_generichash_blake2b_update(&st, c.receiver_nonce.data(), c.receiver_nonce.size());
  crypto_generichash_blake2b_update(&st, header.data(), header.size());
  crypto_generichash_blake2b_update(&st, payload.data(), payload.size());
  uint8_t ctr[8];
  store_u64(ctr, counter);
  crypto_generichash_blake2b_update(&st, ctr, sizeof ctr);
  std::array<uint8_t, kTagSize> out{};
  crypto_generichash_blake2b_final(&st, out.data(), out.size());
  return out;
}

}  // namespace

std::string create_key_file(const std::string& path) {
  if (!sodium_ready()) return "libsodium did not initialise";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return path + ": " + std::strerror(errno);
  Key k;
  randombytes_buf(k.data(), k.size());
  const bool ok = ::write(fd, k.data(), k.size()) == static_cast<ssize_t>(k.size()) && ::fsync(fd) == 0;
  sodium_memzero(k.data(), k.size());
  const std::string why = ok ? "" : path + ": " + std::strerror(errno);
  ::close(fd);
  return why;
}

std::string load_key_file(const std::string& path, Key& out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return path + ": " + std::strerror(errno);
  struct stat st {};
  std::string why;
  if (::fstat(fd, &st) != 0) {
    why = path + ": " + std::strerror(errno);
  } else if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    why = path + ": mode " + mode + " lets others read the key: chmod 600 " + path;
  } else if (st.st_size != static_cast<off_t>(kKeySize)) {
    why = path + ": " + std::to_string(st.st_size) + " bytes, a key is " + std::to_string(kKeySize) +
          " (make one with ground_station keygen)";
  } else if (::read(fd, out.data(), out.size()) != static_cast<ssize_t>(out.size())) {
    why = path + ": short read";
  }
  ::close(fd);
  return why;
}

std::optional<Key> key_from_options(const std::string& key_file, bool insecure, const std::string& address) {
  if (key_file.empty()) {
    boost::system::error_code ec;
    const auto a = boost::asio::ip::make_address(address, ec);
    if (!ec && a.is_loopback()) {
      spdlog::warn("link UNSIGNED, on loopback ({}): only programs on this machine can reach it", address);
      return std::nullopt;
    }
    if (!insecure) {
      throw common::ConfigError("--key", "",
                                "the link on " + address + " would be unsigned: anyone on that network could command the "
                                "drone or feed it false target states. Make a key with `ground_station keygen FILE` and "
                                "give both sides --key FILE, or give --insecure to run unsigned all the same");
    }
    spdlog::warn("link UNSIGNED (--insecure) on {}: anyone on this network can command the drone or feed it false "
                 "target states; make a key with `ground_station keygen FILE` and give both sides --key FILE",
                 address);
    return std::nullopt;
  }
  Key k;
  if (auto why = load_key_file(key_file, k); !why.empty()) throw common::ConfigError("--key", "", why);
  spdlog::info("link signed with the key in {} (BLAKE2b-128 tags, replay window per connection)", key_file);
  return k;
}

Nonce random_nonce() {
  sodium_ready();
  Nonce n;
  randombytes_buf(n.data(), n.size());
  return n;
}

std::array<uint8_t, kAuthTrailerSize> make_trailer(const Key& key, const Context& c, std::span<const uint8_t, kHeaderSize> header,
                                                   std::span<const uint8_t> payload, uint64_t counter) {
  std::array<uint8_t, kAuthTrailerSize> t{};
  store_u64(t.data(), counter);
  const auto g = tag(key, c, header, payload, counter);
  std::memcpy(t.data() + 8, g.data(), g.size());
  return t;
}

void append_signed_frame(const Key& key, const Context& c, uint8_t type, uint32_t sequence,
                         std::span<const uint8_t> payload, uint64_t counter, std::vector<uint8_t>& out) {
  std::array<uint8_t, kHeaderSize> header{};
  write_header(header.data(), type, kFlagAuthTrailer, static_cast<uint32_t>(payload.size()), sequence);
  const auto trailer = make_trailer(key, c, header, payload, counter);
  append_frame(type, sequence, payload, out, kFlagAuthTrailer, trailer);
}

const char* name_of(Verdict v) {
  switch (v) {
    case Verdict::kOk: return "verified";
    case Verdict::kUnsigned: return "unsigned";
    case Verdict::kBadTag: return "bad signature";
    case Verdict::kReplayed: return "replayed";
  }
  return "?";
}

Verdict verify(const Key& key, std::span<const Context> contexts, const FrameView& f, uint64_t& last_counter,
               size_t* matched) {
  if ((f.header.flags & kFlagAuthTrailer) == 0 || f.trailer.size() != kAuthTrailerSize) return Verdict::kUnsigned;
  std::array<uint8_t, kHeaderSize> header{};
  write_header(header.data(), f.header.type, f.header.flags, f.header.payload_length, f.header.sequence);
  const uint64_t counter = load_u64(f.trailer.data());
  size_t match = contexts.size();
  for (size_t i = 0; i < contexts.size(); ++i) {
    const auto want = tag(key, contexts[i], header, f.payload, counter);
    if (sodium_memcmp(want.data(), f.trailer.data() + 8, kTagSize) == 0) {
      match = i;
      break;
    }
  }
  if (match == contexts.size()) return Verdict::kBadTag;
  if (counter <= last_counter) return Verdict::kReplayed;
  last_counter = counter;
  if (matched) *matched = match;
  return Verdict::kOk;
}

}  // namespace alight::protocol::auth
