// The site bundle (lxguard/site/bundle.h): its layout, every refusal with its reason, the
// identity that survives a corrupted config or model, key ids and the next key, the Wi-Fi
// settings and their validation, the image's bound part, the card file.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "lxguard/base/byte_io.h"
#include "lxguard/base/crc32.h"
#include "lxguard/site/bundle.h"

using lxg::BundleCheck;
using lxg::BundleParts;
using lxg::ByteSpan;
using lxg::StatusCode;

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes image() {
  Bytes b(200, 0xE3);
  std::memcpy(b.data() + lxg::kImageMagicOffset, "LXGI", 4);
  const std::uint32_t bound = 150;
  for (int i = 0; i < 4; ++i) b[lxg::kImageMagicOffset + 4 + i] = static_cast<std::uint8_t>(bound >> (8 * i));
  return b;
}

struct Made {
  Bytes key = Bytes(40, 0x11);
  Bytes next_key = Bytes(32, 0x44);
  Bytes config = Bytes(172, 0x22);
  Bytes calibration = Bytes(1000, 0x33);
  Bytes bundle;
};

lxg::BundleWifi wifi() {
  lxg::BundleWifi w;
  std::strcpy(w.ssid, "crossing-42");
  std::strcpy(w.passphrase, "level-crossing");
  w.local_port = 47801;
  w.train_ip = 0xC0A80201u;
  w.train_port = 47800;
  return w;
}

Made make(const Bytes& bound, const char* board = "sama5d3", bool with_model = true, bool with_next = false) {
  Made m;
  if (!with_model) m.calibration.clear();
  if (!with_next) m.next_key.clear();
  BundleParts p;
  p.node_id = 42;
  std::strcpy(p.board, board);
  p.image_sha256 = lxg::sha256(ByteSpan(bound.data(), bound.size()));
  p.key = ByteSpan(m.key.data(), m.key.size());
  p.key_id = 7;
  p.next_key = ByteSpan(m.next_key.data(), m.next_key.size());
  p.next_key_id = with_next ? 8 : 0;
  p.wifi = wifi();
  p.config_blob = ByteSpan(m.config.data(), m.config.size());
  p.calibration = ByteSpan(m.calibration.data(), m.calibration.size());
  m.bundle.resize(lxg::bundle_bytes(m.key.size(), m.config.size(), m.calibration.size(), m.next_key.size()));
  auto n = lxg::encode_bundle(p, lxg::MutableByteSpan(m.bundle.data(), m.bundle.size()));
  REQUIRE(n.is_ok());
  REQUIRE(*n == m.bundle.size());
  return m;
}

BundleCheck check(const Bytes& b, const Bytes& bound, const char* board = "sama5d3", BundleParts* out = nullptr) {
  BundleParts scratch;
  return lxg::check_bundle(ByteSpan(b.data(), b.size()), ByteSpan(bound.data(), bound.size()), board,
                           out ? out : &scratch);
}

void refit_header_crc(Bytes& b) {
  const std::uint32_t crc = lxg::crc32(ByteSpan(b.data(), 252));
  for (int i = 0; i < 4; ++i) b[252 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

}  // namespace

TEST_CASE("bundle: layout as the header's table says, and it checks out for its image and board") {
  const Bytes img = image();
  const auto bound = lxg::image_bound_part(ByteSpan(img.data(), img.size()));
  REQUIRE(bound.is_ok());
  CHECK(bound->size() == 150);
  const Bytes b150(img.begin(), img.begin() + 150);
  const Made m = make(b150);
  const Bytes& b = m.bundle;
  CHECK(std::memcmp(b.data(), "LXGS", 4) == 0);
  CHECK(lxg::load_le16(b.data() + 4) == 2);
  CHECK(lxg::load_le16(b.data() + 6) == 256);
  CHECK(lxg::load_le32(b.data() + 8) == 256 + 40 + 172 + 1000);
  CHECK(lxg::load_le32(b.data() + 12) == 42);
  CHECK(lxg::load_le16(b.data() + 16) == 40);
  CHECK(lxg::load_le16(b.data() + 18) == 7);
  CHECK(lxg::load_le32(b.data() + 20) == 172);
  CHECK(lxg::load_le32(b.data() + 24) == 1000);
  CHECK(std::string(reinterpret_cast<const char*>(b.data() + 28)) == "sama5d3");
  const auto digest = lxg::sha256(ByteSpan(b150.data(), b150.size()));
  CHECK(std::memcmp(b.data() + 44, digest.data(), 32) == 0);
  CHECK(lxg::load_le32(b.data() + 76) == lxg::crc32(ByteSpan(m.key.data(), m.key.size())));
  CHECK(lxg::load_le16(b.data() + 88) == 0);  // no next key
  CHECK(lxg::load_le16(b.data() + 90) == 0);
  CHECK(std::string(reinterpret_cast<const char*>(b.data() + 96)) == "crossing-42");
  CHECK(std::string(reinterpret_cast<const char*>(b.data() + 128)) == "level-crossing");
  CHECK(lxg::load_le16(b.data() + 192) == 47801);
  CHECK(lxg::load_le16(b.data() + 194) == 47800);
  CHECK(lxg::load_le32(b.data() + 196) == 0xC0A80201u);
  CHECK(lxg::load_le32(b.data() + 252) == lxg::crc32(ByteSpan(b.data(), 252)));
  CHECK(b[256] == 0x11);
  CHECK(b[256 + 40] == 0x22);
  CHECK(b[256 + 40 + 172] == 0x33);

  BundleParts parts;
  const BundleCheck c = check(b, b150, "sama5d3", &parts);
  CHECK(c.identity.is_ok());
  CHECK(c.status.is_ok());
  CHECK(parts.node_id == 42);
  CHECK(std::string(parts.board) == "sama5d3");
  CHECK(parts.key.size() == 40);
  CHECK(parts.config_blob.size() == 172);
  CHECK(parts.calibration.size() == 1000);
  CHECK(parts.config_blob.data() == b.data() + 296);
  CHECK(parts.key_id == 7);
  CHECK(parts.next_key.empty());
  CHECK(std::string(parts.wifi.ssid) == "crossing-42");
  CHECK(std::string(parts.wifi.passphrase) == "level-crossing");
  CHECK(parts.wifi.local_port == 47801);
  CHECK(parts.wifi.train_ip == 0xC0A80201u);
  CHECK(parts.wifi.train_port == 47800);

  const Made no_model = make(b150, "sama5d3", false);
  const BundleCheck c2 = check(no_model.bundle, b150, "sama5d3", &parts);
  CHECK(c2.status.is_ok());
  CHECK(parts.calibration.empty());
}

TEST_CASE("bundle: every refusal names what is wrong; a broken config or model keeps the identity") {
  const Bytes bound(64, 7);
  const Made m = make(bound);
  struct Case {
    const char* name;
    Bytes bytes;
    bool identity;
    const char* reason;
  };
  std::vector<Case> cases;
  cases.push_back({"empty slot", {}, false, "bundle: missing"});
  cases.push_back({"zeros", Bytes(4096, 0), false, "bundle: missing (no bundle magic"});
  Bytes v = m.bundle;
  v[4] = 1;  // version 1: no key ids, next key or Wi-Fi; refused, never read as version 2
  refit_header_crc(v);
  cases.push_back({"version 1", v, false, "bundle: unsupported version"});
  Bytes h = m.bundle;
  h[13] ^= 1;  // node id, header CRC not refitted
  cases.push_back({"header bit", h, false, "bundle: bad header CRC"});
  Bytes r = m.bundle;
  r[230] = 1;
  refit_header_crc(r);
  cases.push_back({"reserved", r, false, "bundle: reserved header bytes not zero"});
  Bytes l = m.bundle;
  l[24] ^= 4;  // calibration length disagrees with the total
  refit_header_crc(l);
  cases.push_back({"lengths", l, false, "bundle: part lengths disagree"});
  Bytes t = m.bundle;
  t.resize(t.size() - 1);
  cases.push_back({"truncated", t, false, "bundle: truncated"});
  Bytes k = m.bundle;
  k[260] ^= 1;
  cases.push_back({"key bit", k, false, "bundle: bad key CRC"});
  Bytes c = m.bundle;
  c[256 + 40 + 5] ^= 1;
  cases.push_back({"config bit", c, true, "bundle: bad config blob CRC"});
  Bytes cal = m.bundle;
  cal.back() ^= 1;
  cases.push_back({"model bit", cal, true, "bundle: bad calibration file CRC"});
  cases.push_back({"another board", m.bundle, true, "bundle: made for another board"});
  Bytes s = m.bundle;
  s[96 + 13] = 'x';  // a byte after the SSID's end (and its NUL)
  refit_header_crc(s);
  cases.push_back({"ssid padding", s, false, "bundle: wifi.ssid: bytes after its end not zero"});
  Bytes ps = m.bundle;
  std::memset(ps.data() + 128, 0, 64);
  std::memcpy(ps.data() + 128, "short", 5);
  refit_header_crc(ps);
  cases.push_back({"short passphrase", ps, false, "bundle: wifi.passphrase: WPA2 needs 8..63"});
  Bytes lp = m.bundle;
  lp[192] = lp[193] = 0;
  refit_header_crc(lp);
  cases.push_back({"local port 0", lp, false, "bundle: wifi.local_port"});
  Bytes ti = m.bundle;
  std::memset(ti.data() + 196, 0, 4);
  refit_header_crc(ti);
  cases.push_back({"train address 0", ti, false, "bundle: uplink.dest_ip"});
  const Made two = make(bound, "sama5d3", true, true);
  Bytes nk = two.bundle;
  nk[256 + 40 + 3] ^= 1;
  cases.push_back({"next key bit", nk, false, "bundle: bad next key CRC"});
  Bytes same = two.bundle;
  same[90] = 7;  // the next key under the key's id
  refit_header_crc(same);
  cases.push_back({"next key id", same, false, "bundle: the next key has the key's id"});
  for (const Case& x : cases) {
    INFO(x.name);
    const char* board = std::string(x.name) == "another board" ? "zynq-qemu" : "sama5d3";
    BundleParts parts;
    const BundleCheck got = check(x.bytes, bound, board, &parts);
    CHECK(got.identity.is_ok() == x.identity);
    CHECK(!got.status.is_ok());
    CHECK(std::string(got.status.reason()).find(x.reason) == 0);
    if (x.identity) {
      CHECK(parts.node_id == 42);
      CHECK(parts.key.size() == 40);
    } else {
      CHECK(parts.key.empty());
      CHECK(std::string(got.identity.reason()) == got.status.reason());
    }
  }
  const Bytes other(64, 8);
  const BundleCheck img = check(m.bundle, other);
  CHECK(img.identity.is_ok());
  CHECK(std::string(img.status.reason()).find("bundle: made for another firmware image") == 0);
  CHECK(img.status.code() == StatusCode::kFailedPrecondition);
}

TEST_CASE("bundle: a next key for a rotation, with its own id") {
  const Bytes bound(64, 7);
  const Made m = make(bound, "sama5d3", true, true);
  CHECK(lxg::load_le16(m.bundle.data() + 88) == 32);
  CHECK(lxg::load_le16(m.bundle.data() + 90) == 8);
  CHECK(lxg::load_le32(m.bundle.data() + 92) == lxg::crc32(ByteSpan(m.next_key.data(), m.next_key.size())));
  CHECK(m.bundle[256 + 40] == 0x44);
  BundleParts parts;
  const BundleCheck c = check(m.bundle, bound, "sama5d3", &parts);
  REQUIRE(c.status.is_ok());
  CHECK(parts.key_id == 7);
  CHECK(parts.next_key_id == 8);
  REQUIRE(parts.next_key.size() == 32);
  CHECK(parts.next_key[0] == 0x44);
  CHECK(parts.config_blob.size() == 172);
  CHECK(parts.config_blob[0] == 0x22);
}

TEST_CASE("bundle: the Wi-Fi settings' rules, each refusal naming the field") {
  CHECK(lxg::validate_wifi(wifi()).is_ok());
  CHECK(lxg::validate_wifi(lxg::BundleWifi{}).is_ok());  // none: the node has no uplink
  struct Case {
    const char* name;
    lxg::BundleWifi w;
    const char* reason;
  };
  std::vector<Case> cases;
  lxg::BundleWifi w = wifi();
  w.passphrase[0] = '\0';
  CHECK(lxg::validate_wifi(w).is_ok());  // an open network
  std::memset(w.passphrase, 'a', 64);     // 64 hex digits: a raw PSK
  CHECK(lxg::validate_wifi(w).is_ok());
  w.passphrase[10] = 'g';
  cases.push_back({"64 non-hex", w, "bundle: wifi.passphrase: 64 characters must be hex digits"});
  w = wifi();
  std::strcpy(w.passphrase, "seven77");
  cases.push_back({"7 characters", w, "bundle: wifi.passphrase: WPA2 needs 8..63"});
  w = wifi();
  std::strcpy(w.passphrase, "tab\there!");
  cases.push_back({"control", w, "bundle: wifi.passphrase: only printable ASCII"});
  w = wifi();
  std::strcpy(w.ssid, "line\nbreak");
  cases.push_back({"ssid control", w, "bundle: wifi.ssid: control characters"});
  w = lxg::BundleWifi{};
  w.local_port = 1;
  cases.push_back({"port without ssid", w, "bundle: wifi.ssid: empty, but"});
  w = wifi();
  w.train_port = 0;
  cases.push_back({"train port", w, "bundle: uplink.port"});
  for (const Case& c : cases) {
    INFO(c.name);
    const lxg::Status st = lxg::validate_wifi(c.w);
    CHECK(!st.is_ok());
    CHECK(std::string(st.reason()).find(c.reason) == 0);
  }
}

TEST_CASE("bundle: the encoder refuses what no node could use") {
  const Bytes key(32, 1), cfg(172, 2);
  BundleParts p;
  p.node_id = 1;
  std::strcpy(p.board, "host");
  p.key = ByteSpan(key.data(), key.size());
  p.config_blob = ByteSpan(cfg.data(), cfg.size());
  Bytes out(4096);
  const lxg::MutableByteSpan o(out.data(), out.size());
  CHECK(lxg::encode_bundle(p, o).is_ok());
  BundleParts q = p;
  q.node_id = 0;
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q = p;
  const Bytes short_key(31, 1), long_key(65, 1);
  q.key = ByteSpan(short_key.data(), short_key.size());
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q.key = ByteSpan(long_key.data(), long_key.size());
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q = p;
  q.config_blob = ByteSpan();
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q = p;
  q.board[0] = '\0';
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q = p;
  std::strcpy(q.board, "sixteen-chars-xx");
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q = p;
  std::strcpy(q.wifi.ssid, "net");  // a network without its ports and train address
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q = p;
  q.next_key = ByteSpan(key.data(), key.size());
  q.next_key_id = q.key_id;  // the same id twice
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  q.next_key = ByteSpan(short_key.data(), short_key.size());
  q.next_key_id = 9;
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  const Bytes huge(lxg::kBundleSlotBytes, 3);
  q = p;
  q.calibration = ByteSpan(huge.data(), huge.size());
  CHECK(!lxg::encode_bundle(q, o).is_ok());
  CHECK(lxg::encode_bundle(p, lxg::MutableByteSpan(out.data(), 100)).status().code() == StatusCode::kResourceExhausted);
}

TEST_CASE("bundle: the image's bound part, and the card file") {
  Bytes img = image();
  CHECK(lxg::image_bound_part(ByteSpan(img.data(), 30)).status().code() == StatusCode::kMalformed);
  Bytes bad = img;
  bad[lxg::kImageMagicOffset] = 'X';
  CHECK(!lxg::image_bound_part(ByteSpan(bad.data(), bad.size())).is_ok());
  Bytes longer = img;
  longer[lxg::kImageMagicOffset + 4] = 250;  // 250 > 200 bytes given
  CHECK(!lxg::image_bound_part(ByteSpan(longer.data(), longer.size())).is_ok());

  const Bytes bundle(300, 0xB5);
  Bytes card(lxg::kBundleSlotOffset + bundle.size());
  const auto n = lxg::bundle_card(ByteSpan(img.data(), img.size()), ByteSpan(bundle.data(), bundle.size()),
                                  lxg::MutableByteSpan(card.data(), card.size()));
  REQUIRE(n.is_ok());
  CHECK(*n == lxg::kBundleSlotOffset + 300);
  CHECK(std::memcmp(card.data(), img.data(), img.size()) == 0);
  CHECK(card[img.size()] == 0);
  CHECK(card[lxg::kBundleSlotOffset - 1] == 0);
  CHECK(card[lxg::kBundleSlotOffset] == 0xB5);
  CHECK(!lxg::bundle_card(ByteSpan(img.data(), img.size()), ByteSpan(bundle.data(), bundle.size()),
                          lxg::MutableByteSpan(card.data(), 100)).is_ok());
}
