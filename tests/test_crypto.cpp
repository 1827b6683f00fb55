// SHA-256 against the FIPS 180 examples, HMAC-SHA256 against every RFC 4231 test case, and the
// streaming interface against one-shot hashing at every split point.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <string>

#include "lxguard/link/crypto.h"

namespace {

std::string hex(const std::uint8_t* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}
std::string hex(const lxg::Sha256Digest& d) { return hex(d.data(), d.size()); }

lxg::ByteSpan bytes(const std::string& s) {
  return lxg::ByteSpan(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

std::string sha_hex(const std::string& s) { return hex(lxg::sha256(bytes(s))); }

std::string hmac_hex(const std::string& key, const std::string& data) {
  return hex(lxg::hmac_sha256(bytes(key), bytes(data)));
}

const std::string k448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
const std::string k896 =
    "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopq"
    "rsmnopqrstnopqrstu";

}  // namespace

TEST_CASE("sha256: FIPS 180 examples") {
  CHECK(sha_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha_hex(k448) == "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha_hex(k896) == "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST_CASE("sha256: one million 'a', one shot and in uneven pieces") {
  static std::uint8_t million[1000000];
  std::memset(million, 'a', sizeof(million));
  const std::string want = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
  CHECK(hex(lxg::sha256(lxg::ByteSpan(million, sizeof(million)))) == want);

  lxg::Sha256 h;
  std::size_t done = 0, step = 1;
  while (done < sizeof(million)) {  // pieces of 1, 2, 3, ... 1000 bytes, crossing every offset
    const std::size_t n = std::min(step, sizeof(million) - done);
    h.update(million + done, n);
    done += n;
    step = step % 1000 + 1;
  }
  CHECK(hex(h.finish()) == want);
}

TEST_CASE("sha256: padding boundaries (lengths around 55, 56, 64 and two blocks)") {
  // Digests of n x 'a' from Python's hashlib, an independent implementation.
  struct V {
    std::size_t n;
    const char* digest;
  };
  const V v[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {57, "f13b2d724659eb3bf47f2dd6af1accc87b81f09f59f2b75e5c0bed6589dfe8c6"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
      {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
      {120, "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"},
      {127, "c57e9278af78fa3cab38667bef4ce29d783787a2f731d4e12200270f0c32320a"},
      {128, "6836cf13bac400e9105071cd6af47084dfacad4e5e302c94bfed24e013afb73e"},
      {129, "c12cb024a2e5551cca0e08fce8f1c5e314555cc3fef6329ee994a3db752166ae"},
  };
  for (const auto& t : v) {
    INFO("n = " << t.n);
    CHECK(sha_hex(std::string(t.n, 'a')) == t.digest);
  }
}

TEST_CASE("sha256: streaming equals one shot at every split point, and reset() reuses") {
  const std::string msg = k896 + k448;  // 168 bytes: three blocks with padding
  const auto want = lxg::sha256(bytes(msg));
  lxg::Sha256 h;
  for (std::size_t a = 0; a <= msg.size(); ++a) {
    for (std::size_t b = a; b <= msg.size(); b += 7) {
      h.reset();
      const auto* p = reinterpret_cast<const std::uint8_t*>(msg.data());
      h.update(p, a);
      h.update(p + a, 0);  // empty updates change nothing
      h.update(p + a, b - a);
      h.update(p + b, msg.size() - b);
      REQUIRE(h.finish() == want);
    }
  }
}

TEST_CASE("hmac-sha256: RFC 4231 test cases 1 to 7") {
  // 1: 20-byte key, short data.
  CHECK(hmac_hex(std::string(20, '\x0b'), "Hi There") ==
        "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  // 2: key shorter than the output.
  CHECK(hmac_hex("Jefe", "what do ya want for nothing?") ==
        "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  // 3: combined key and data of 0xaa / 0xdd.
  CHECK(hmac_hex(std::string(20, '\xaa'), std::string(50, '\xdd')) ==
        "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  // 4: 25-byte key 0x01..0x19.
  std::string key4;
  for (int i = 1; i <= 25; ++i) key4 += static_cast<char>(i);
  CHECK(hmac_hex(key4, std::string(50, '\xcd')) ==
        "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
  // 5: the RFC publishes only the first 128 bits.
  CHECK(hmac_hex(std::string(20, '\x0c'), "Test With Truncation").substr(0, 32) ==
        "a3b6167473100ee06e0c796c2955552b");
  // 6 and 7: 131-byte key, longer than a block, hashed first.
  CHECK(hmac_hex(std::string(131, '\xaa'),
                 "Test Using Larger Than Block-Size Key - Hash Key First") ==
        "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  CHECK(hmac_hex(std::string(131, '\xaa'),
                 "This is a test using a larger than block-size key and a larger than block-size "
                 "data. The key needs to be hashed before being used by the HMAC algorithm.") ==
        "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

TEST_CASE("hmac-sha256: a keyed object reuses its pads, streams, and equals the one-shot form") {
  const std::string key(131, '\xaa');
  const std::string data =
      "This is a test using a larger than block-size key and a larger than block-size "
      "data. The key needs to be hashed before being used by the HMAC algorithm.";
  lxg::HmacSha256 mac(bytes(key));
  for (int round = 0; round < 3; ++round) {  // finish() restarts the message under the same key
    for (std::size_t split = 0; split <= data.size(); split += 13) {
      mac.update(bytes(data.substr(0, split)));
      mac.update(bytes(data.substr(split)));
      REQUIRE(hex(mac.finish()) ==
              "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
    }
  }
  // reset() drops a half-written message.
  mac.update(bytes("garbage"));
  mac.reset();
  mac.update(bytes(data));
  CHECK(hex(mac.finish()) == "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
  // A key of exactly one block is used as is; one byte more is hashed: the tags differ.
  CHECK(hmac_hex(std::string(64, 'k'), "x") != hmac_hex(std::string(65, 'k'), "x"));
  // Keys that differ only past the first block still give different tags (hashed, not cut).
  CHECK(hmac_hex(std::string(100, 'k') + "a", "x") != hmac_hex(std::string(100, 'k') + "b", "x"));
  // An empty key is legal HMAC (zero pad); set_key replaces the key entirely.
  lxg::HmacSha256 m2(bytes("first key"));
  m2.set_key(lxg::ByteSpan());
  m2.update(bytes("x"));
  CHECK(hex(m2.finish()) == hmac_hex("", "x"));
}

TEST_CASE("constant_time_equal: equality over n bytes, difference at any position") {
  std::uint8_t a[32], b[32];
  for (int i = 0; i < 32; ++i) a[i] = b[i] = static_cast<std::uint8_t>(i * 7 + 1);
  CHECK(lxg::constant_time_equal(a, b, 32));
  CHECK(lxg::constant_time_equal(a, b, 0));
  for (int i = 0; i < 32; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      b[i] = static_cast<std::uint8_t>(b[i] ^ (1u << bit));
      REQUIRE_FALSE(lxg::constant_time_equal(a, b, 32));
      b[i] = a[i];
    }
  }
  b[31] ^= 1;
  CHECK(lxg::constant_time_equal(a, b, 31));  // only the first n bytes count
}

TEST_CASE("secure_wipe zeroes the buffer") {
  std::uint8_t k[40];
  std::memset(k, 0xa5, sizeof(k));
  lxg::secure_wipe(k, sizeof(k));
  for (auto v : k) REQUIRE(v == 0);
}
