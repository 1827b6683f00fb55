// Helpers for host tests: running the lxguard CLI (one-shot commands, and a child whose output
// is read line by line while the test talks to it), and scratch directories.
#pragma once

#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace lxg::test {

inline const std::string kLxguard = std::string(LXG_BUILD_DIR) + "/host/lxguard";

struct Ran {
  int status = -1;  // exit status, -1 when the command did not exit normally
  std::string out;  // stdout and stderr together
};

inline Ran run(const std::string& cmd) {
  Ran r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// A command whose stdout (and stderr) is read one line at a time. The command must bound its
// own lifetime (lxguard listen --timeout-ms), so a read never waits forever.
class Child {
 public:
  explicit Child(const std::string& cmd) : p_(popen((cmd + " 2>&1").c_str(), "r")) {}
  ~Child() { finish(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // The next line without its newline; false at end of output.
  bool line(std::string* out) {
    if (!p_) return false;
    out->clear();
    std::array<char, 8192> buf{};
    while (fgets(buf.data(), static_cast<int>(buf.size()), p_)) {
      *out += buf.data();
      if (!out->empty() && out->back() == '\n') {
        out->pop_back();
        return true;
      }
    }
    return !out->empty();
  }
  // Waits for the exit and returns its status (-1 when it did not exit normally).
  int finish() {
    if (!p_) return status_;
    const int st = pclose(p_);
    p_ = nullptr;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return status_;
  }

 private:
  FILE* p_;
  int status_ = -1;
};

// A fresh directory under /tmp, removed with everything in it at the end of the scope.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/lxg-host-test-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // Writes `content` to path()/name and returns that path.
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::string path_;
};

}  // namespace lxg::test
