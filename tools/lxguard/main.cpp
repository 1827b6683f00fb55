// lxguard: the host CLI over the same core the firmware runs.
#include <cstdio>
#include <cstring>

#include "lxguard/base/version.h"
#include "tools/lxguard/commands.h"

namespace {

using lxg::cli::Command;

constexpr Command kCommands[] = {
    {"decode", lxg::cli::cmd_decode, "decode a VLP-16 capture to CSV points, or summarise it"},
    {"image", lxg::cli::cmd_image, "run one image kernel on PGM files (OpenCV-exact)"},
    {"run", lxg::cli::cmd_run, "run the detection pipeline on a capture or live UDP (JSON Lines)"},
    {"calibrate", lxg::cli::cmd_calibrate, "learn the background model of a site"},
    {"sim", lxg::cli::cmd_sim, "simulate a level crossing seen by a VLP-16 (pcap + labels)"},
    {"eval", lxg::cli::cmd_eval, "score detections against labels with the paper's metrics"},
    {"explore", lxg::cli::cmd_explore, "the paper's parameter exploration"},
    {"render", lxg::cli::cmd_render, "PNG images of every stage of one frame"},
    {"listen", lxg::cli::cmd_listen, "the train side: verify and print alert messages"},
    {"config", lxg::cli::cmd_config, "check a JSON config or turn it into the firmware blob"},
    {"replay", lxg::cli::cmd_replay, "send a capture's Ethernet frames over UDP (into QEMU's netdev)"},
    {"bundle", lxg::cli::cmd_bundle, "make, show or check a site bundle (config, model, key) for a firmware image"},
    {"esp-sim", lxg::cli::cmd_esp_sim, "a simulated ESP-AT Wi-Fi module for the node's UART (tests)"},
    {"view", lxg::cli::cmd_view, "the commissioning view: the crossing live in a browser, the CR drawn on it"},
};

void print_help(std::FILE* out) {
  std::fprintf(out,
               "lxguard %s: obstacle detection for railway level crossings (VLP-16 lidar)\n\n"
               "usage: lxguard COMMAND [options]    (lxguard COMMAND --help for its options)\n\n"
               "commands:\n",
               lxg::kVersion);
  for (const auto& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out, "\n  --help     this text\n  --version  print the version\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_help(stderr);
    return 2;
  }
  const char* name = argv[1];
  if (!std::strcmp(name, "--help") || !std::strcmp(name, "-h") || !std::strcmp(name, "help")) {
    print_help(stdout);
    return 0;
  }
  if (!std::strcmp(name, "--version")) {
    std::printf("lxguard %s\n", lxg::kVersion);
    return 0;
  }
  for (const auto& c : kCommands)
    if (!std::strcmp(name, c.name)) return c.run(argc - 1, argv + 1);
  std::fprintf(stderr, "lxguard: unknown command '%s' (see lxguard --help)\n", name);
  return 2;
}
