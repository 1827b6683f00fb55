// lxguard bundle: a bundle the node accepts (decoded here with the core's check), bound to the
// image given; --show and its verdicts; the card file; refusals that name their reason.
#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lxguard/site/bundle.h"
#include "lxguard/site/config.h"
#include "tests/host/cli_helpers.h"
#include "tests/support/lidar_test_data.h"

using lxg::test::kLxguard;
using lxg::test::run;
using lxg::test::TempDir;

namespace {

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// A stand-in for build/BOARD/firmware.bin: vector table, then "LXGI" and its bound length.
std::string fake_image(const TempDir& d, const std::string& name, char fill) {
  std::string img(4096, fill);
  std::memcpy(&img[lxg::kImageMagicOffset], "LXGI", 4);
  const std::uint32_t bound = 3000;
  for (int i = 0; i < 4; ++i) img[lxg::kImageMagicOffset + 4 + i] = static_cast<char>(bound >> (8 * i));
  return d.write(name, img);
}

}  // namespace

TEST_CASE("bundle cli: config, model and key bound to an image; the core accepts it; --show; --card") {
  TempDir d;
  const std::string fw = fake_image(d, "firmware.bin", 'A');
  const std::string key = d.write("node.key", "00112233445566778899aabbccddeeff0123456789abcdef0f1e2d3c4b5a6978\n");
  const std::string cfg = d.write("site.json",
      R"({"lidar":{"source_ip":"0.0.0.0"},"fov_cdeg":[27000,9000],"cr_mm":{"x":[-4000,3000],"y":[300,3000],"z":[-1700,2300]},"background":{"frame":1,"mode":"learned"},"node":{"id":9}})");
  const std::string model = d.path() + "/site.lxbg";
  REQUIRE(run(kLxguard + " calibrate --pcap " + lxgtest::kGoPcap + " --config " + cfg + " --out " + model).status == 0);

  const std::string out = d.path() + "/site.bundle", card = d.path() + "/lxguard.bin";
  auto r = run(kLxguard + " bundle --config " + cfg + " --calibration " + model + " --key " + key +
               " --firmware " + fw + " --board sama5d3 --out " + out + " --card " + card);
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("for node 9, board sama5d3") != std::string::npos);

  const auto bundle = slurp(out);
  const auto image = slurp(fw);
  lxg::BundleParts parts;
  const auto check = lxg::check_bundle(lxg::ByteSpan(bundle.data(), bundle.size()),
                                       lxg::ByteSpan(image.data(), 3000), "sama5d3", &parts);
  CHECK(check.status.is_ok());
  CHECK(parts.node_id == 9);
  CHECK(parts.key.size() == 32);
  CHECK(parts.calibration.size() == slurp(model).size());
  lxg::Config decoded;
  CHECK(lxg::decode_config_blob(parts.config_blob, &decoded).is_ok());
  CHECK(decoded.node.id == 9);
  CHECK(decoded.background.mode == lxg::BackgroundMode::kLearned);

  const auto c = slurp(card);
  REQUIRE(c.size() == lxg::kBundleSlotOffset + bundle.size());
  CHECK(std::equal(image.begin(), image.end(), c.begin()));
  CHECK(std::equal(bundle.begin(), bundle.end(), c.begin() + lxg::kBundleSlotOffset));

  auto show = run(kLxguard + " bundle --show " + out + " --firmware " + fw + " --board sama5d3");
  CHECK(show.status == 0);
  CHECK(show.out.find("\"node_id\":9") != std::string::npos);
  CHECK(show.out.find("\"bound_to_firmware\":true") != std::string::npos);
  auto other = run(kLxguard + " bundle --show " + out + " --firmware " + fake_image(d, "other.bin", 'B') + " --board sama5d3");
  CHECK(other.status == 1);
  CHECK(other.out.find("made for another firmware image") != std::string::npos);
  auto alone = run(kLxguard + " bundle --show " + out);
  CHECK(alone.status == 0);
  CHECK(alone.out.find("\"parts_intact\":true") != std::string::npos);
}

TEST_CASE("bundle cli: refusals name their reason") {
  TempDir d;
  const std::string fw = fake_image(d, "firmware.bin", 'A');
  const std::string key = d.write("node.key", "ffeeddccbbaa99887766554433221100fedcba98765432100123456789abcdef\n");
  const std::string cfg = d.write("site.json", "{}");
  const std::string out = d.path() + "/b";
  auto no_board = run(kLxguard + " bundle --config " + cfg + " --key " + key + " --firmware " + fw + " --out " + out);
  CHECK(no_board.status == 2);
  CHECK(no_board.out.find("--board") != std::string::npos);
  const std::string not_image = d.write("firmware.elf", "\x7f" "ELF" + std::string(200, 'e'));
  auto elf = run(kLxguard + " bundle --config " + cfg + " --key " + key + " --firmware " + not_image +
                 " --board zynq-qemu --out " + out);
  CHECK(elf.status == 2);
  CHECK(elf.out.find("not an lxguard firmware image") != std::string::npos);
  const std::string moved = d.write("moved.json", R"({"cr_mm":{"x":[-12000,12500]}})");
  const std::string model = d.write("m.lxbg", "not a model");
  auto bad_model = run(kLxguard + " bundle --config " + moved + " --calibration " + model + " --key " + key +
                       " --firmware " + fw + " --board zynq-qemu --out " + out);
  CHECK(bad_model.status == 2);
  CHECK(bad_model.out.find("m.lxbg") != std::string::npos);
  auto short_key = run(kLxguard + " bundle --config " + cfg + " --key " + d.write("k", "abcd") + " --firmware " + fw +
                       " --board zynq-qemu --out " + out);
  CHECK(short_key.status == 2);
  auto broken = d.write("broken.bundle", std::string(200, 'x'));
  auto show = run(kLxguard + " bundle --show " + broken);
  CHECK(show.status == 1);
  CHECK(show.out.find("bundle: missing") != std::string::npos);
}

TEST_CASE("bundle cli: Wi-Fi settings, the train's address from the config, key ids and a next key") {
  TempDir d;
  const std::string fw = fake_image(d, "firmware.bin", 'A');
  const std::string key = d.write("node.key", "00112233445566778899aabbccddeeff0123456789abcdef0f1e2d3c4b5a6978\n");
  const std::string next = d.write("next.key", "ffeeddccbbaa99887766554433221100fedcba98765432100123456789abcdef\n");
  const std::string cfg = d.write("site.json", R"({"node":{"id":5},"uplink":{"dest_ip":"10.1.2.3","port":47900}})");
  const std::string pass = d.write("wifi.pass", "level-crossing\n");
  const std::string out = d.path() + "/site.bundle";
  const std::string base = kLxguard + " bundle --config " + cfg + " --key " + key + " --firmware " + fw +
                           " --board zynq-qemu --out " + out;
  auto r = run(base + " --key-id 3 --next-key " + next + " --wifi-ssid crossing-5 --wifi-pass-file " + pass +
               " --local-port 47902");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("key id 3 and next key id 4") != std::string::npos);
  CHECK(r.out.find("Wi-Fi \"crossing-5\" to 10.1.2.3:47900") != std::string::npos);
  const auto bundle = slurp(out);
  const auto image = slurp(fw);
  lxg::BundleParts parts;
  const auto check = lxg::check_bundle(lxg::ByteSpan(bundle.data(), bundle.size()),
                                       lxg::ByteSpan(image.data(), 3000), "zynq-qemu", &parts);
  REQUIRE(check.status.is_ok());
  CHECK(parts.key_id == 3);
  CHECK(parts.next_key_id == 4);
  CHECK(parts.next_key.size() == 32);
  CHECK(std::string(parts.wifi.ssid) == "crossing-5");
  CHECK(std::string(parts.wifi.passphrase) == "level-crossing");  // the file's newline dropped
  CHECK(parts.wifi.local_port == 47902);
  CHECK(parts.wifi.train_ip == 0x0A010203u);
  CHECK(parts.wifi.train_port == 47900);
  auto show = run(kLxguard + " bundle --show " + out);
  CHECK(show.out.find("\"key_id\":3,\"next_key_bytes\":32,\"next_key_id\":4") != std::string::npos);
  CHECK(show.out.find("\"wifi\":{\"ssid\":\"crossing-5\",\"passphrase_set\":true,\"local_port\":47902,"
                      "\"train\":\"10.1.2.3:47900\"}") != std::string::npos);
  CHECK(show.out.find("level-crossing") == std::string::npos);  // the secret is not printed

  // Refusals name the field.
  auto short_pass = run(base + " --wifi-ssid x --wifi-pass-file " + d.write("p2", "seven77"));
  CHECK(short_pass.status == 2);
  CHECK(short_pass.out.find("wifi.passphrase") != std::string::npos);
  auto long_ssid = run(base + " --wifi-ssid " + std::string(33, 's'));
  CHECK(long_ssid.status == 2);
  CHECK(long_ssid.out.find("wifi.ssid") != std::string::npos);
  auto orphan = run(base + " --local-port 5");
  CHECK(orphan.status == 2);
  CHECK(orphan.out.find("--wifi-ssid") != std::string::npos);
  auto same_id = run(base + " --key-id 2 --next-key " + next + " --next-key-id 2");
  CHECK(same_id.status == 2);
  CHECK(same_id.out.find("--next-key-id") != std::string::npos);
}
