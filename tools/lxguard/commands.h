// The lxguard subcommands. Each is `int cmd_NAME(int argc, char** argv)` with argv[0] the
// subcommand's name, returning the process exit status (0 ok, 1 the job failed, 2 bad usage or
// input), and lives in tools/lxguard/cmd_NAME.cpp.
#pragma once

namespace lxg::cli {

struct Command {
  const char* name;
  int (*run)(int argc, char** argv);
  const char* summary;
};

int cmd_decode(int argc, char** argv);
int cmd_image(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_calibrate(int argc, char** argv);
int cmd_sim(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_explore(int argc, char** argv);
int cmd_render(int argc, char** argv);
int cmd_listen(int argc, char** argv);
int cmd_config(int argc, char** argv);
int cmd_replay(int argc, char** argv);
int cmd_bundle(int argc, char** argv);
int cmd_esp_sim(int argc, char** argv);
int cmd_view(int argc, char** argv);

}  // namespace lxg::cli
