// Subcommands whose issue has not landed yet. Each is a weak definition: the real one in
// tools/lxguard/cmd_NAME.cpp replaces it at link time, with no edit here. They say so plainly
// and fail, so nobody mistakes a missing feature for a clean result.
#include <cstdio>

#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {
int pending(const char* name, const char* issue) {
  std::fprintf(stderr, "lxguard %s: not implemented yet (%s)\n", name, issue);
  return 2;
}
}  // namespace

#define LXG_PENDING(fn, name, issue) \
  __attribute__((weak)) int fn(int, char**) { return pending(name, issue); }

LXG_PENDING(cmd_decode, "decode", "the VLP-16 ingest issue")
LXG_PENDING(cmd_image, "image", "the image-kernel issue")
LXG_PENDING(cmd_run, "run", "the objects and tracking issue")
LXG_PENDING(cmd_calibrate, "calibrate", "the self-calibration issue")
LXG_PENDING(cmd_sim, "sim", "the simulator issue")
LXG_PENDING(cmd_eval, "eval", "the simulator issue")
LXG_PENDING(cmd_explore, "explore", "the simulator issue")
LXG_PENDING(cmd_render, "render", "the simulator issue")
LXG_PENDING(cmd_listen, "listen", "the objects and tracking issue")
LXG_PENDING(cmd_config, "config", "the objects and tracking issue")

}  // namespace lxg::cli
