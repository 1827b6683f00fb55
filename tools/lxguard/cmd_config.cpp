// lxguard config: check a JSON config, print the defaults, write or read the firmware blob.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

int fail(const std::string& why) {
  std::fprintf(stderr, "lxguard config: %s\n", why.c_str());
  return 2;
}

void print_json(const Config& c) { std::printf("%s\n", tools::config_to_json(c).c_str()); }

int write_blob(const std::string& config_path, const std::string& out_path) {
  Config c;
  std::string error;
  if (!tools::load_config_file(config_path, &c, &error)) return fail(error);
  std::vector<std::uint8_t> blob(kConfigBlobBytes);
  auto n = encode_config_blob(c, MutableByteSpan(blob.data(), blob.size()));
  if (!n.is_ok()) return fail(config_path + ": " + n.status().reason());
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(blob.data()), static_cast<std::streamsize>(*n));
  out.close();
  if (!out) return fail(out_path + ": cannot write");
  std::printf("wrote %s: %zu bytes, config blob version %u (node.key_file is not included)\n",
              out_path.c_str(), *n, static_cast<unsigned>(kConfigBlobVersion));
  return 0;
}

int show_blob(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path + ": cannot read");
  // A blob is kConfigBlobBytes; read a little more so that an oversized file is named as such.
  std::vector<char> data(4096);
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  data.resize(static_cast<std::size_t>(in.gcount()));
  Config c;
  const Status st = decode_config_blob(
      ByteSpan(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()), &c);
  if (!st.is_ok()) return fail(path + ": " + st.reason());
  print_json(c);
  return 0;
}

}  // namespace

int cmd_config(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--check F | --blob F OUT | --show-blob B | --defaults",
      "Validates a JSON config (every field optional, defaults are the paper's values) and prints\n"
      "the effective config, or the one-line reason naming the field; writes the firmware's\n"
      "binary blob (versioned, CRC-32) from it; decodes a blob back to JSON.",
      {{"check", "F", "validate config F and print the effective config as JSON"},
       {"blob", "F", "write the firmware blob of config F to the file OUT (positional)"},
       {"show-blob", "B", "decode and validate firmware blob B, print it as JSON"},
       {"defaults", nullptr, "print the default config as JSON"}},
      &code);
  if (!args) return code;
  const int modes = args->has("check") + args->has("blob") + args->has("show-blob") + args->has("defaults");
  if (modes != 1) return fail("choose exactly one of --check, --blob, --show-blob, --defaults (see --help)");
  const auto& pos = args->positional();
  if (args->has("blob")) {
    if (pos.size() != 1) return fail("--blob F OUT: needs the output file OUT");
    return write_blob(args->get("blob"), pos[0]);
  }
  if (!pos.empty()) return fail("unexpected argument '" + pos[0] + "'");
  if (args->has("defaults")) {
    print_json(Config());
    return 0;
  }
  if (args->has("show-blob")) return show_blob(args->get("show-blob"));
  Config c;
  std::string error;
  if (!tools::load_config_file(args->get("check"), &c, &error)) return fail(error);
  print_json(c);
  return 0;
}

}  // namespace lxg::cli
