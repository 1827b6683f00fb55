// SHA-256 (FIPS 180-4) and HMAC-SHA256 (RFC 2104), our own code: the firmware has no crypto
// library to lean on. No allocation, no tables beyond the 64 round constants, fixed-size state.
//
// Streaming use:  Sha256 h; h.update(a); h.update(b); h.finish(digest);  (then reset() to reuse)
// One shot:       sha256(data, digest);  hmac_sha256(key, data, tag);
// For many MACs under one key (the alert uplink), build one HmacSha256 from the key: it keeps the
// hashed inner and outer pads, so each message costs two compressions less and the raw key need
// not be kept anywhere.
//
// Verify tags with constant_time_equal(), never memcmp: memcmp's early exit tells an attacker
// how many leading bytes of a forged tag were right.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"

namespace lxg {

inline constexpr std::size_t kSha256DigestBytes = 32;
inline constexpr std::size_t kSha256BlockBytes = 64;

using Sha256Digest = std::array<std::uint8_t, kSha256DigestBytes>;

class Sha256 {
 public:
  Sha256() { reset(); }

  // Back to the initial state (H0 of FIPS 180-4 section 5.3.3).
  void reset();
  void update(ByteSpan data);
  void update(const std::uint8_t* data, std::size_t size) { update(ByteSpan(data, size)); }
  // Pads, writes the digest and leaves the object in an undefined state: reset() before reuse.
  void finish(std::uint8_t* digest_out);
  Sha256Digest finish() {
    Sha256Digest d{};
    finish(d.data());
    return d;
  }

 private:
  void compress(const std::uint8_t* block);

  std::uint32_t state_[8];
  std::uint64_t total_bytes_;
  std::uint8_t buffer_[kSha256BlockBytes];
  std::size_t buffered_;
};

void sha256(ByteSpan data, std::uint8_t* digest_out);
Sha256Digest sha256(ByteSpan data);

// HMAC-SHA256 under one key. Keys longer than a block are hashed first (RFC 2104); any length,
// including 0, is accepted here: the key-length policy (kMinKeyBytes) belongs to the callers.
class HmacSha256 {
 public:
  HmacSha256() { set_key(ByteSpan()); }
  explicit HmacSha256(ByteSpan key) { set_key(key); }

  // Derives the pads from `key` and starts a message. Intermediate key material is wiped.
  void set_key(ByteSpan key);
  // Starts a new message under the same key.
  void reset() { inner_ = inner_start_; }
  void update(ByteSpan data) { inner_.update(data); }
  void update(const std::uint8_t* data, std::size_t size) { inner_.update(ByteSpan(data, size)); }
  // Writes the 32-byte tag and starts a new message under the same key.
  void finish(std::uint8_t* tag_out);
  Sha256Digest finish() {
    Sha256Digest t{};
    finish(t.data());
    return t;
  }

 private:
  Sha256 inner_;        // the running inner hash of the current message
  Sha256 inner_start_;  // H after absorbing (K ^ ipad)
  Sha256 outer_start_;  // H after absorbing (K ^ opad)
};

void hmac_sha256(ByteSpan key, ByteSpan data, std::uint8_t* tag_out);
Sha256Digest hmac_sha256(ByteSpan key, ByteSpan data);

// HKDF-SHA256 (RFC 5869): extract PRK = HMAC(salt, ikm), then expand T(1) || T(2) || ... with
// T(i) = HMAC(PRK, T(i-1) || info || i) into okm. The session keys of the alert link come from
// here (session.h). okm may be 1..kMaxHkdfBytes long; false (okm untouched) beyond that or when
// it is empty. The PRK and every T(i) are wiped before returning.
inline constexpr std::size_t kMaxHkdfBytes = 255 * kSha256DigestBytes;
[[nodiscard]] bool hkdf_sha256(ByteSpan salt, ByteSpan ikm, ByteSpan info, MutableByteSpan okm);

// true when a[0..n) == b[0..n); the time taken depends on n only, never on where they differ.
bool constant_time_equal(const std::uint8_t* a, const std::uint8_t* b, std::size_t n);

// Overwrites n bytes with zeros in a way the compiler may not drop as a dead store.
void secure_wipe(void* p, std::size_t n);

}  // namespace lxg
