// lxguard bundle: make a site bundle (lxguard/site/bundle.h) bound to a firmware image, show or
// check one, and write the SAMA5D3's card file (image + bundle at the bundle slot's offset).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lxguard/link/crypto.h"
#include "lxguard/site/bundle.h"
#include "lxguard/site/calib_file.h"
#include "lxguard/site/config.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/ipv4_addr.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

int fail(const std::string& why, int code = 2) {
  std::fprintf(stderr, "lxguard bundle: %s\n", why.c_str());
  return code;
}

bool read_all(const std::string& path, std::size_t limit, std::vector<std::uint8_t>* out, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = path + ": cannot open";
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (out->size() > limit) {
    *error = path + ": larger than " + std::to_string(limit) + " bytes";
    return false;
  }
  return true;
}

bool write_all(const std::string& path, const std::uint8_t* data, std::size_t n, std::string* error) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
  f.close();
  if (!f) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

std::string hex(const std::uint8_t* p, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The board a firmware image was built for, from its path (build/<board>/firmware.bin).
std::string board_from_path(const std::string& path) {
  for (const char* b : {"sama5d3", "zynq-qemu"})
    if (path.find(std::string("/") + b + "/") != std::string::npos || path.rfind(std::string(b) + "/", 0) == 0) return b;
  return "";
}

struct Image {
  std::vector<std::uint8_t> bin;
  Sha256Digest digest{};
  std::size_t bound = 0;
};

bool load_image(const std::string& path, Image* img, std::string* error) {
  if (!read_all(path, kBundleSlotOffset, &img->bin, error)) {
    *error += " (firmware.bin must end before the bundle slot at 4 MiB)";
    return false;
  }
  const auto part = image_bound_part(ByteSpan(img->bin.data(), img->bin.size()));
  if (!part.is_ok()) {
    *error = path + ": " + part.status().reason() + " (give build/BOARD/firmware.bin, not the .elf)";
    return false;
  }
  img->bound = part->size();
  img->digest = sha256(*part);
  return true;
}

// The Wi-Fi uplink's settings from the command line (--wifi-ssid, --wifi-pass-file, --local-port)
// and the train's address from the config; validated as the node will (validate_wifi).
bool wifi_settings(const tools::Args& args, const Config& config, BundleWifi* w, std::string* error) {
  *w = BundleWifi{};
  if (!args.has("wifi-ssid")) {
    if (args.has("wifi-pass-file") || args.has("local-port")) {
      *error = "--wifi-pass-file and --local-port need --wifi-ssid";
      return false;
    }
    return true;  // no uplink: the node reports uplink_down
  }
  const std::string ssid = args.get("wifi-ssid");
  if (ssid.empty() || ssid.size() > kBundleSsidBytes) {
    *error = "--wifi-ssid: wifi.ssid must be 1..32 bytes";
    return false;
  }
  std::snprintf(w->ssid, sizeof w->ssid, "%s", ssid.c_str());
  if (args.has("wifi-pass-file")) {
    std::vector<std::uint8_t> pass;
    if (!read_all(args.get("wifi-pass-file"), 4096, &pass, error)) return false;
    while (!pass.empty() && (pass.back() == '\n' || pass.back() == '\r')) pass.pop_back();  // the file's newline
    if (pass.size() > kBundlePassphraseBytes) {
      *error = args.get("wifi-pass-file") + ": bundle: wifi.passphrase: longer than 64 characters";
      return false;
    }
    std::memcpy(w->passphrase, pass.data(), pass.size());
    std::fill(pass.begin(), pass.end(), 0);
  }
  std::string why;
  const auto port = args.get_int("local-port", 47801, 1, 65535, &why);
  if (!port) {
    *error = "--local-port: " + why;
    return false;
  }
  w->local_port = static_cast<std::uint16_t>(*port);
  w->train_ip = config.uplink.dest_ip;
  w->train_port = config.uplink.port;
  const Status st = validate_wifi(*w);
  if (!st.is_ok()) *error = st.reason();
  return st.is_ok();
}

int make(const tools::Args& args) {
  std::string error;
  const std::string out = args.get("out");
  const std::string fw = args.get("firmware");
  if (out.empty()) return fail("--out OUT: where to write the bundle");
  if (fw.empty()) return fail("--firmware FW: the firmware.bin the bundle is bound to");
  const std::string board = args.has("board") ? args.get("board") : board_from_path(fw);
  if (board.empty()) return fail("--board: cannot tell the board from " + fw + " (sama5d3 or zynq-qemu)");
  if (args.has("config") == args.has("blob")) return fail("give exactly one of --config C.json or --blob B");

  Config config;
  std::vector<std::uint8_t> blob(kConfigBlobBytes);
  if (args.has("config")) {
    if (!tools::load_config_file(args.get("config"), &config, &error)) return fail(error);
    const auto n = encode_config_blob(config, MutableByteSpan(blob.data(), blob.size()));
    if (!n.is_ok()) return fail(args.get("config") + ": " + n.status().reason());
  } else {
    if (!read_all(args.get("blob"), 4096, &blob, &error)) return fail(error);
    const Status st = decode_config_blob(ByteSpan(blob.data(), blob.size()), &config);
    if (!st.is_ok()) return fail(args.get("blob") + ": " + st.reason());
  }

  std::vector<std::uint8_t> key;
  const std::string key_path = args.has("key") ? args.get("key") : tools::resolve_key_file(args.get("config"), config);
  if (!tools::read_key_file(key_path, &key, &error)) return fail(error);
  if (key.size() > kMaxBundleKeyBytes) return fail(key_path + ": a bundle carries keys of 32..64 bytes");
  const auto key_id = args.get_int("key-id", 1, 0, 65535, &error);
  if (!key_id) return fail("--key-id: " + error);
  std::vector<std::uint8_t> next_key;
  std::optional<std::int64_t> next_key_id = 0;
  if (args.has("next-key")) {
    if (!tools::read_key_file(args.get("next-key"), &next_key, &error)) return fail(error);
    if (next_key.size() > kMaxBundleKeyBytes) return fail(args.get("next-key") + ": a bundle carries keys of 32..64 bytes");
    next_key_id = args.get_int("next-key-id", *key_id + 1 <= 65535 ? *key_id + 1 : 0, 0, 65535, &error);
    if (!next_key_id) return fail("--next-key-id: " + error);
    if (*next_key_id == *key_id) return fail("--next-key-id must differ from --key-id");
  } else if (args.has("next-key-id")) {
    return fail("--next-key-id needs --next-key");
  }
  BundleWifi wifi;
  if (!wifi_settings(args, config, &wifi, &error)) return fail(error);

  std::vector<std::uint8_t> calibration;
  if (args.has("calibration")) {
    const std::string cal = args.get("calibration");
    if (!read_all(cal, kBundleSlotBytes, &calibration, &error)) return fail(error);
    // Refused here, naming the field, rather than by the node at the crossing.
    static Background bg;
    static RangeGate gate;
    const Status st = decode_calibration_file(ByteSpan(calibration.data(), calibration.size()),
                                              calibration_geometry(config), &bg, nullptr, &gate);
    if (!st.is_ok()) return fail(cal + ": " + st.reason() + " (for this config)");
  }

  Image img;
  if (!load_image(fw, &img, &error)) return fail(error);
  BundleParts parts;
  parts.node_id = config.node.id;
  std::snprintf(parts.board, sizeof parts.board, "%s", board.c_str());
  if (board.size() >= kBundleBoardBytes) return fail("--board: at most 15 characters");
  parts.image_sha256 = img.digest;
  parts.key = ByteSpan(key.data(), key.size());
  parts.key_id = static_cast<std::uint16_t>(*key_id);
  parts.next_key = ByteSpan(next_key.data(), next_key.size());
  parts.next_key_id = static_cast<std::uint16_t>(*next_key_id);
  parts.wifi = wifi;
  parts.config_blob = ByteSpan(blob.data(), blob.size());
  parts.calibration = ByteSpan(calibration.data(), calibration.size());
  std::vector<std::uint8_t> bundle(bundle_bytes(key.size(), blob.size(), calibration.size(), next_key.size()));
  const auto n = encode_bundle(parts, MutableByteSpan(bundle.data(), bundle.size()));
  std::fill(next_key.begin(), next_key.end(), 0);
  if (!n.is_ok()) return fail(n.status().reason());
  if (!write_all(out, bundle.data(), *n, &error)) return fail(error, 1);
  std::printf("wrote %s: %zu bytes, site bundle version %u for node %u, board %s, image %s (%zu bytes bound), %s, "
              "key id %u%s, %s\n",
              out.c_str(), *n, static_cast<unsigned>(kBundleVersion), static_cast<unsigned>(config.node.id),
              board.c_str(), hex(img.digest.data(), 8).c_str(), img.bound,
              calibration.empty() ? "no model (the node calibrates on site)" : "with the calibration file",
              static_cast<unsigned>(parts.key_id),
              parts.next_key.empty() ? "" : (" and next key id " + std::to_string(parts.next_key_id)).c_str(),
              wifi.ssid[0] ? ("Wi-Fi " + json_string(wifi.ssid) + " to " + tools::format_ipv4(wifi.train_ip) + ":" +
                              std::to_string(wifi.train_port)).c_str()
                           : "no Wi-Fi uplink (the node reports uplink_down)");
  if (args.has("card")) {
    std::vector<std::uint8_t> card(kBundleSlotOffset + *n);
    const auto c = bundle_card(ByteSpan(img.bin.data(), img.bin.size()), ByteSpan(bundle.data(), *n),
                               MutableByteSpan(card.data(), card.size()));
    if (!c.is_ok()) return fail(c.status().reason());
    if (!write_all(args.get("card"), card.data(), *c, &error)) return fail(error, 1);
    std::printf("wrote %s: %zu bytes: the image, then the bundle at offset 0x%X (copy it to the card under the "
                "name AT91Bootstrap loads)\n",
                args.get("card").c_str(), *c, static_cast<unsigned>(kBundleSlotOffset));
  }
  return 0;
}

int show(const tools::Args& args) {
  std::string error;
  std::vector<std::uint8_t> bytes;
  const std::string path = args.get("show");
  if (!read_all(path, kBundleSlotBytes, &bytes, &error)) return fail(error);
  Image img;
  const bool have_fw = args.has("firmware");
  if (have_fw && !load_image(args.get("firmware"), &img, &error)) return fail(error);
  std::string board = args.has("board") ? args.get("board") : have_fw ? board_from_path(args.get("firmware")) : "";
  BundleParts parts;
  const std::vector<std::uint8_t> bound(img.bin.begin(), img.bin.begin() + static_cast<std::ptrdiff_t>(img.bound));
  const BundleCheck check = check_bundle(ByteSpan(bytes.data(), bytes.size()), ByteSpan(bound.data(), bound.size()),
                                         board.c_str(), &parts);
  if (!check.identity.is_ok()) return fail(path + ": " + check.identity.reason(), 1);
  std::string s = "{\"bundle\":" + json_string(path) + ",\"version\":" + std::to_string(kBundleVersion) +
                  ",\"node_id\":" + std::to_string(parts.node_id) + ",\"board\":" + json_string(parts.board) +
                  ",\"image_sha256\":\"" + hex(parts.image_sha256.data(), parts.image_sha256.size()) +
                  "\",\"key_bytes\":" + std::to_string(parts.key.size()) +
                  ",\"key_id\":" + std::to_string(parts.key_id) +
                  ",\"next_key_bytes\":" + std::to_string(parts.next_key.size()) +
                  ",\"next_key_id\":" + std::to_string(parts.next_key_id) +
                  ",\"wifi\":{\"ssid\":" + json_string(parts.wifi.ssid) +
                  ",\"passphrase_set\":" + (parts.wifi.passphrase[0] ? "true" : "false") +
                  ",\"local_port\":" + std::to_string(parts.wifi.local_port) +
                  ",\"train\":" + json_string(parts.wifi.ssid[0] ? tools::format_ipv4(parts.wifi.train_ip) + ":" +
                                                                       std::to_string(parts.wifi.train_port)
                                                                 : "") +
                  "}" +
                  ",\"calibration_bytes\":" + std::to_string(parts.calibration.size());
  Config config;
  const Status cfg = decode_config_blob(parts.config_blob, &config);
  if (cfg.is_ok()) s += ",\"config\":" + tools::config_to_json(config, -1);
  else s += ",\"config_error\":" + json_string(cfg.reason());
  // Bound to the image given: the full check. Without one, only the parts' own integrity.
  const bool parts_ok = check.status.is_ok() || check.status.code() == StatusCode::kFailedPrecondition;
  const bool bound_ok = have_fw && check.status.is_ok();
  s += ",\"parts_intact\":" + std::string(parts_ok ? "true" : "false");
  if (have_fw) s += ",\"bound_to_firmware\":" + std::string(bound_ok ? "true" : "false");
  if (!check.status.is_ok() && (have_fw || !parts_ok)) s += ",\"refused\":" + json_string(check.status.reason());
  s += "}";
  std::printf("%s\n", s.c_str());
  if (!parts_ok || (have_fw && !bound_ok) || !cfg.is_ok()) return 1;
  return 0;
}

}  // namespace

int cmd_bundle(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--config C.json | --blob B  --firmware FW --out OUT [options] | --show F [--firmware FW]",
      "Makes a site bundle: the config (as the firmware's blob), the calibration file (optional:\n"
      "without one the node learns its model on site), the node key with its id (and a next key\n"
      "for a rotation) and the Wi-Fi uplink's settings (the train's address is the config's\n"
      "uplink.dest_ip and uplink.port), bound to the firmware\n"
      "image it goes with (SHA-256 of its code and constants, and the board's name). The\n"
      "firmware finds it at image base + 4 MiB and refuses to monitor with a bad or missing one.\n"
      "--card also writes the SAMA5D3's card file: the image padded to 4 MiB, then the bundle.\n"
      "--show prints a bundle as JSON and checks it (against --firmware when given).",
      {{"config", "C", "JSON config (ARCHITECTURE.md); its node.id is the bundle's node"},
       {"blob", "B", "a config blob from lxguard config --blob, instead of --config"},
       {"calibration", "F", "calibration file from lxguard calibrate (checked against the config)"},
       {"key", "K", "node key file (default: node.key_file of the config)"},
       {"key-id", "I", "the key's id, named by every session frame (default 1)"},
       {"next-key", "K2", "a second key for a rotation: the node answers challenges under both"},
       {"next-key-id", "I2", "its id (default: key id + 1)"},
       {"wifi-ssid", "S", "the Wi-Fi network the node joins (1..32 bytes); without it, no uplink"},
       {"wifi-pass-file", "P", "file holding its WPA2 passphrase (8..63 characters, or 64 hex digits); none: open"},
       {"local-port", "N", "the node's UDP port for the train's datagrams (default 47801)"},
       {"firmware", "FW", "build/BOARD/firmware.bin the bundle is bound to"},
       {"board", "B", "sama5d3 or zynq-qemu (default: from the firmware's path)"},
       {"out", "OUT", "the bundle file to write"},
       {"card", "CARD", "also write the card file (image + bundle at the slot offset)"},
       {"show", "F", "print bundle F as JSON; exit 1 when it is refused"}},
      &code);
  if (!args) return code;
  if (!args->positional().empty()) return fail("unexpected argument '" + args->positional()[0] + "'");
  return args->has("show") ? show(*args) : make(*args);
}

}  // namespace lxg::cli
