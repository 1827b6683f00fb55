#include "lxguard/link/crypto.h"

#include <cstring>

namespace lxg {
namespace {

// FIPS 180-4 section 4.2.2: first 32 bits of the fractional parts of the cube roots of the
// first 64 primes.
constexpr std::uint32_t kRound[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
};

// Section 5.3.3: first 32 bits of the fractional parts of the square roots of the first 8 primes.
constexpr std::uint32_t kInitial[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                       0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};

constexpr std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

// SHA-256 is big-endian throughout (section 3.1).
inline std::uint32_t load_be(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}
inline void store_be(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

constexpr std::uint8_t kIpad = 0x36;
constexpr std::uint8_t kOpad = 0x5c;

// One round of section 6.2.2 step 3 with the eight working variables renamed instead of moved:
// the caller rotates the argument order, so no round shuffles registers (h = g, g = f, ...).
inline void round(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t& d,
                  std::uint32_t e, std::uint32_t f, std::uint32_t g, std::uint32_t& h,
                  std::uint32_t k_plus_w) {
  const std::uint32_t t1 =
      h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k_plus_w;
  const std::uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
  d += t1;
  h = t1 + t2;
}

}  // namespace

void Sha256::reset() {
  std::memcpy(state_, kInitial, sizeof(state_));
  total_bytes_ = 0;
  buffered_ = 0;
  std::memset(buffer_, 0, sizeof(buffer_));
}

// Section 6.2.2. The whole schedule W[0..63] first (256 bytes of stack), then the rounds eight
// at a time, so that the variable renaming above repeats exactly.
void Sha256::compress(const std::uint8_t* block) {
  std::uint32_t w[64];
  for (int t = 0; t < 16; ++t) w[t] = load_be(block + 4 * t);
  for (int t = 16; t < 64; ++t) {
    const std::uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
    const std::uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
    w[t] = w[t - 16] + s0 + w[t - 7] + s1;
  }
  std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
  std::uint32_t e = state_[4], f = state_[5], g = state_[6], h = state_[7];
  for (int t = 0; t < 64; t += 8) {
    round(a, b, c, d, e, f, g, h, kRound[t + 0] + w[t + 0]);
    round(h, a, b, c, d, e, f, g, kRound[t + 1] + w[t + 1]);
    round(g, h, a, b, c, d, e, f, kRound[t + 2] + w[t + 2]);
    round(f, g, h, a, b, c, d, e, kRound[t + 3] + w[t + 3]);
    round(e, f, g, h, a, b, c, d, kRound[t + 4] + w[t + 4]);
    round(d, e, f, g, h, a, b, c, kRound[t + 5] + w[t + 5]);
    round(c, d, e, f, g, h, a, b, kRound[t + 6] + w[t + 6]);
    round(b, c, d, e, f, g, h, a, kRound[t + 7] + w[t + 7]);
  }
  state_[0] += a;
  state_[1] += b;
  state_[2] += c;
  state_[3] += d;
  state_[4] += e;
  state_[5] += f;
  state_[6] += g;
  state_[7] += h;
}

void Sha256::update(ByteSpan data) {
  const std::uint8_t* p = data.data();
  std::size_t n = data.size();
  if (n == 0) return;  // also keeps a null data() away from memcpy
  total_bytes_ += n;
  if (buffered_ > 0) {
    const std::size_t take = n < kSha256BlockBytes - buffered_ ? n : kSha256BlockBytes - buffered_;
    std::memcpy(buffer_ + buffered_, p, take);
    buffered_ += take;
    p += take;
    n -= take;
    if (buffered_ < kSha256BlockBytes) return;
    compress(buffer_);
    buffered_ = 0;
  }
  // Whole blocks straight from the caller's memory: no copy.
  for (; n >= kSha256BlockBytes; n -= kSha256BlockBytes, p += kSha256BlockBytes) compress(p);
  if (n > 0) {
    std::memcpy(buffer_, p, n);
    buffered_ = n;
  }
}

// Section 5.1.1: append 0x80, zeros to 56 mod 64, then the message length in bits (u64 BE).
void Sha256::finish(std::uint8_t* digest_out) {
  const std::uint64_t bits = total_bytes_ * 8;
  buffer_[buffered_++] = 0x80;
  if (buffered_ > kSha256BlockBytes - 8) {
    std::memset(buffer_ + buffered_, 0, kSha256BlockBytes - buffered_);
    compress(buffer_);
    buffered_ = 0;
  }
  std::memset(buffer_ + buffered_, 0, kSha256BlockBytes - 8 - buffered_);
  store_be(buffer_ + 56, static_cast<std::uint32_t>(bits >> 32));
  store_be(buffer_ + 60, static_cast<std::uint32_t>(bits));
  compress(buffer_);
  for (int i = 0; i < 8; ++i) store_be(digest_out + 4 * i, state_[i]);
  secure_wipe(buffer_, sizeof(buffer_));
  buffered_ = 0;
}

void sha256(ByteSpan data, std::uint8_t* digest_out) {
  Sha256 h;
  h.update(data);
  h.finish(digest_out);
}

Sha256Digest sha256(ByteSpan data) {
  Sha256Digest d{};
  sha256(data, d.data());
  return d;
}

void HmacSha256::set_key(ByteSpan key) {
  // K0: the key, or its hash when longer than a block, zero-padded to one block (RFC 2104).
  std::uint8_t k0[kSha256BlockBytes] = {};
  if (key.size() > kSha256BlockBytes) {
    sha256(key, k0);
  } else if (!key.empty()) {
    std::memcpy(k0, key.data(), key.size());
  }
  std::uint8_t pad[kSha256BlockBytes];
  for (std::size_t i = 0; i < kSha256BlockBytes; ++i) pad[i] = static_cast<std::uint8_t>(k0[i] ^ kIpad);
  inner_start_.reset();
  inner_start_.update(ByteSpan(pad, sizeof(pad)));
  for (std::size_t i = 0; i < kSha256BlockBytes; ++i) pad[i] = static_cast<std::uint8_t>(k0[i] ^ kOpad);
  outer_start_.reset();
  outer_start_.update(ByteSpan(pad, sizeof(pad)));
  secure_wipe(k0, sizeof(k0));
  secure_wipe(pad, sizeof(pad));
  inner_ = inner_start_;
}

void HmacSha256::finish(std::uint8_t* tag_out) {
  std::uint8_t inner_digest[kSha256DigestBytes];
  inner_.finish(inner_digest);
  Sha256 outer = outer_start_;
  outer.update(ByteSpan(inner_digest, sizeof(inner_digest)));
  outer.finish(tag_out);
  secure_wipe(inner_digest, sizeof(inner_digest));
  reset();
}

void hmac_sha256(ByteSpan key, ByteSpan data, std::uint8_t* tag_out) {
  HmacSha256 mac(key);
  mac.update(data);
  mac.finish(tag_out);
}

Sha256Digest hmac_sha256(ByteSpan key, ByteSpan data) {
  Sha256Digest t{};
  hmac_sha256(key, data, t.data());
  return t;
}

bool hkdf_sha256(ByteSpan salt, ByteSpan ikm, ByteSpan info, MutableByteSpan okm) {
  if (okm.empty() || okm.size() > kMaxHkdfBytes) return false;
  std::uint8_t prk[kSha256DigestBytes];
  hmac_sha256(salt, ikm, prk);
  HmacSha256 expand(ByteSpan(prk, sizeof prk));
  secure_wipe(prk, sizeof prk);
  std::uint8_t t[kSha256DigestBytes];
  std::size_t done = 0;
  for (std::uint8_t i = 1; done < okm.size(); ++i) {
    if (i > 1) expand.update(t, sizeof t);
    expand.update(info);
    expand.update(&i, 1);
    expand.finish(t);
    const std::size_t n = okm.size() - done < sizeof t ? okm.size() - done : sizeof t;
    std::memcpy(okm.data() + done, t, n);
    done += n;
  }
  secure_wipe(t, sizeof t);
  return true;
}

bool constant_time_equal(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  // Every byte is read and folded in; the volatile accumulator keeps the compiler from
  // turning the loop back into an early exit.
  volatile std::uint8_t diff = 0;
  for (std::size_t i = 0; i < n; ++i) diff = static_cast<std::uint8_t>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

void secure_wipe(void* p, std::size_t n) {
  volatile std::uint8_t* v = static_cast<volatile std::uint8_t*>(p);
  for (std::size_t i = 0; i < n; ++i) v[i] = 0;
}

}  // namespace lxg
