// Runs a shell command for the host CLI tests: exit status and stdout + stderr together.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace lxg::testing {

struct Ran {
  int status;       // exit status, -1 when the command did not exit normally
  std::string out;  // stdout and stderr, interleaved as written
};

inline Ran run_command(const std::string& cmd) {
  Ran r{-1, {}};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace lxg::testing
