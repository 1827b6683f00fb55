// The web server of `lxguard view`: one page and its scripts from a local folder (built from
// npm packages at build time: nothing is fetched from outside the machine), the frame stream as
// server-sent events, the points as binary, the stage images as PNG, and the commands (play,
// pause, step, seek, calibrate, apply and save a config). Listens on 127.0.0.1 only: the page
// can write files (save) and must not be reachable from the network.
#pragma once

#include <string>

#include "tools/view/player.h"

namespace lxg::view {

struct ServerOptions {
  int port = 8080;       // 0: any free port (printed)
  std::string web_dir;   // index.html, view.js, three.module.js, ...
};

// Serves until SIGINT or SIGTERM; runs the player's loop on its own thread. Returns the exit
// status (0, or 2 with one line on stderr when the port cannot be had).
int serve(Player& player, const ServerOptions& options);

}  // namespace lxg::view
