// Our SHA-256 and HMAC-SHA256 against OpenSSL's, an independent implementation, on thousands of
// random messages (0..300 bytes) and keys (0..200 bytes, crossing the 64-byte block where keys
// start being hashed), fed to our streaming interface in random pieces.
#include <catch2/catch.hpp>

#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/kdf.h>

#include <random>
#include <vector>

#include "lxguard/link/crypto.h"

namespace {

lxg::Sha256Digest openssl_sha256(const std::vector<std::uint8_t>& m) {
  lxg::Sha256Digest d{};
  unsigned int n = 0;
  REQUIRE(EVP_Digest(m.data(), m.size(), d.data(), &n, EVP_sha256(), nullptr) == 1);
  REQUIRE(n == d.size());
  return d;
}

lxg::Sha256Digest openssl_hmac(const std::vector<std::uint8_t>& k, const std::vector<std::uint8_t>& m) {
  lxg::Sha256Digest d{};
  unsigned int n = 0;
  // OpenSSL wants a non-null key pointer even for an empty key.
  static const std::uint8_t empty = 0;
  REQUIRE(HMAC(EVP_sha256(), k.empty() ? &empty : k.data(), static_cast<int>(k.size()), m.data(),
               m.size(), d.data(), &n) != nullptr);
  REQUIRE(n == d.size());
  return d;
}

std::vector<std::uint8_t> random_bytes(std::mt19937& rng, std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

// Feeds `m` in pieces cut at random points (some empty).
template <typename H>
void feed_in_pieces(H& h, const std::vector<std::uint8_t>& m, std::mt19937& rng) {
  std::size_t at = 0;
  while (at < m.size()) {
    const std::size_t n = std::min<std::size_t>(rng() % 80, m.size() - at);
    h.update(m.data() + at, n);
    at += n;
  }
}

}  // namespace

TEST_CASE("sha256 matches OpenSSL on random inputs, one shot and streamed") {
  std::mt19937 rng(0x5a256u);
  lxg::Sha256 h;
  for (int i = 0; i < 4000; ++i) {
    const auto m = random_bytes(rng, rng() % 301);
    const auto want = openssl_sha256(m);
    INFO("length " << m.size());
    REQUIRE(lxg::sha256(lxg::ByteSpan(m.data(), m.size())) == want);
    h.reset();
    feed_in_pieces(h, m, rng);
    REQUIRE(h.finish() == want);
  }
}

TEST_CASE("hmac-sha256 matches OpenSSL on random keys and messages, one shot and streamed") {
  std::mt19937 rng(0x4231u);
  for (int i = 0; i < 4000; ++i) {
    const auto k = random_bytes(rng, rng() % 201);
    const auto m = random_bytes(rng, rng() % 301);
    const auto want = openssl_hmac(k, m);
    INFO("key " << k.size() << " bytes, message " << m.size() << " bytes");
    REQUIRE(lxg::hmac_sha256(lxg::ByteSpan(k.data(), k.size()), lxg::ByteSpan(m.data(), m.size())) ==
            want);
    lxg::HmacSha256 mac(lxg::ByteSpan(k.data(), k.size()));
    feed_in_pieces(mac, m, rng);
    REQUIRE(mac.finish() == want);
    // The same keyed object, a second message: the pads were kept, not consumed.
    const auto m2 = random_bytes(rng, rng() % 301);
    feed_in_pieces(mac, m2, rng);
    REQUIRE(mac.finish() == openssl_hmac(k, m2));
  }
}

TEST_CASE("hkdf-sha256 matches OpenSSL on random salts, keys, infos and lengths", "[session]") {
  std::mt19937 rng(0x4b3fu);
  for (int i = 0; i < 300; ++i) {
    const auto salt = random_bytes(rng, rng() % 100);
    const auto ikm = random_bytes(rng, 1 + rng() % 100);
    const auto info = random_bytes(rng, rng() % 60);
    const std::size_t len = 1 + rng() % 200;
    std::vector<std::uint8_t> ours(len), theirs(len);
    REQUIRE(lxg::hkdf_sha256(lxg::ByteSpan(salt.data(), salt.size()), lxg::ByteSpan(ikm.data(), ikm.size()),
                             lxg::ByteSpan(info.data(), info.size()), lxg::MutableByteSpan(ours.data(), len)));
    EVP_PKEY_CTX* ctx = EVP_PKEY_CTX_new_id(EVP_PKEY_HKDF, nullptr);
    REQUIRE(ctx != nullptr);
    static const std::uint8_t empty = 0;
    REQUIRE(EVP_PKEY_derive_init(ctx) == 1);
    REQUIRE(EVP_PKEY_CTX_set_hkdf_md(ctx, EVP_sha256()) == 1);
    REQUIRE(EVP_PKEY_CTX_set1_hkdf_salt(ctx, salt.empty() ? &empty : salt.data(), static_cast<int>(salt.size())) == 1);
    REQUIRE(EVP_PKEY_CTX_set1_hkdf_key(ctx, ikm.data(), static_cast<int>(ikm.size())) == 1);
    if (!info.empty()) REQUIRE(EVP_PKEY_CTX_add1_hkdf_info(ctx, info.data(), static_cast<int>(info.size())) == 1);
    std::size_t out_len = len;
    REQUIRE(EVP_PKEY_derive(ctx, theirs.data(), &out_len) == 1);
    EVP_PKEY_CTX_free(ctx);
    REQUIRE(out_len == len);
    INFO("case " << i);
    REQUIRE(ours == theirs);
  }
}
