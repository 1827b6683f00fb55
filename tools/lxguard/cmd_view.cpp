// lxguard view: the commissioning view. A local web page (http://127.0.0.1:PORT/) with the
// crossing as a 3D point cloud, the CR as a box to move and resize, the objects and the node's
// state frame by frame, the paper's stage images, and buttons to calibrate and to save the
// config (tools/view: player.h, server.h).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lxguard/commands.h"
#include "tools/view/player.h"
#include "tools/view/server.h"

namespace lxg::cli {
namespace {

int fail(const std::string& why) {
  std::fprintf(stderr, "lxguard view: %s\n", why.c_str());
  return 2;
}

// The page is built next to the binary (make: BUILD/host/view-web).
std::string default_web_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("view-web") : (exe.parent_path() / "view-web").string();
}

}  // namespace

int cmd_view(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F | --udp PORT [--config C] [--background B] [--port P]",
      "Serves the commissioning view on http://127.0.0.1:P/ (local only): every sweep's point\n"
      "cloud (the CR's static returns grey, its foreground orange once a model exists, the\n"
      "scene around the CR dim), the CR as a box to drag or type, the objects with their ids,\n"
      "boxes and velocity arrows exactly as `lxguard run` reports them, the node's state, alarm\n"
      "and fault, and the paper's stage images (lxguard render). With --pcap: play, pause, step\n"
      "and a timeline. Buttons calibrate on the next sweeps and save the config (checked as\n"
      "`lxguard config --check` checks it) where you say. Stop it with Ctrl-C.",
      {{"pcap", "F", "a capture to play (pcap/pcapng, or raw 1206-byte records with --raw)"},
       {"raw", nullptr, "F is raw 1206-byte payloads back to back"},
       {"udp", "PORT", "live lidar data on this UDP port"},
       {"bind", "ADDR", "with --udp: the local address to bind (default 0.0.0.0)"},
       {"silence-ms", "T", "with --udp: report a silent lidar after T ms without data (default 1000)"},
       {"config", "C", "JSON config (defaults: the paper's values)"},
       {"background", "B", "calibration file or golden PGM (default: calibrate from the input)"},
       {"port", "P", "the page's TCP port on 127.0.0.1 (default 8080; 0: any free one, printed)"},
       {"play", nullptr, "start playing the capture at once (default: paused before frame 0)"},
       {"web", "DIR", "the page's files (default: view-web next to the lxguard binary)"}},
      &code);
  if (!args) return code;
  std::string error;
  if (args->has("pcap") == args->has("udp")) return fail("give exactly one of --pcap F or --udp PORT");
  const auto port = args->get_int("port", 8080, 0, 65535, &error);
  const auto udp_port = args->get_int("udp", 0, 1, 65535, &error);
  const auto silence_ms = args->get_int("silence-ms", 1000, 10, 3600000, &error);
  if (!port || !udp_port || !silence_ms) return fail(error);

  Config config;
  const std::string config_path = args->get("config");
  if (!config_path.empty() && !tools::load_config_file(config_path, &config, &error)) return fail(error);
  view::ViewSource source;
  source.pcap = args->get("pcap");
  source.raw = args->has("raw");
  source.udp_port = static_cast<int>(*udp_port);
  source.bind = args->get("bind", "0.0.0.0");
  source.silence_ms = static_cast<int>(*silence_ms);
  static view::Player player;  // holds the scene's buffers
  if (!player.open(source, config, config_path.empty() ? "config" : config_path, args->get("background"), &error))
    return fail(error);
  if (args->has("play")) (void)player.play(1.0);
  view::ServerOptions options;
  options.port = static_cast<int>(*port);
  options.web_dir = args->get("web", default_web_dir());
  return view::serve(player, options);
}

}  // namespace lxg::cli
