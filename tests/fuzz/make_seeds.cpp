// Writes the fuzz seed corpus (into the folder given as argv[1]) from the real captures under
// ../shared/data, in the input layout of fuzz_ingest.cpp. Run at build time: the captures are
// never copied into the repository.
#include <cstdio>
#include <string>
#include <vector>

#include "tests/support/lidar_test_data.h"

namespace {
using Bytes = std::vector<std::uint8_t>;

void add_chunk(Bytes& b, const Bytes& c) {
  b.push_back(static_cast<std::uint8_t>(c.size()));
  b.push_back(static_cast<std::uint8_t>(c.size() >> 8));
  b.insert(b.end(), c.begin(), c.end());
}

bool write(const std::string& dir, const std::string& name, const Bytes& b) {
  std::FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
  if (!f) return false;
  std::fwrite(b.data(), 1, b.size(), f);
  std::fclose(f);
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  int written = 0;
  struct Src {
    std::string path, name;
  };
  const Src srcs[] = {{lxgtest::kGoPcap, "go"}, {lxgtest::kNebula, "dual"}, {lxgtest::kRustVlp16, "p21"},
                      {lxgtest::kHdl32eRust, "hdl"}, {lxgtest::kVlp32c, "vlp32c"}, {lxgtest::kMrpt, "mrpt"}};
  for (const auto& s : srcs) {
    const auto dg = lxgtest::datagrams(s.path);
    if (dg.size() < 4) {
      std::fprintf(stderr, "make_seeds: %s: no datagrams\n", s.path.c_str());
      return 1;
    }
    for (std::uint8_t window = 0; window < 4; ++window) {
      Bytes payloads = {static_cast<std::uint8_t>(0 | window << 2)};
      Bytes frames = {static_cast<std::uint8_t>(1 | window << 2 | 0x30)};
      Bytes mutate = {static_cast<std::uint8_t>(3 | window << 2)};
      for (std::size_t i = 0; i < 4; ++i) {
        add_chunk(payloads, dg[i].payload);
        add_chunk(frames, lxgtest::make_frame(dg[i].payload));
      }
      add_chunk(mutate, dg[0].payload);
      for (int k = 0; k < 3; ++k) add_chunk(mutate, Bytes{static_cast<std::uint8_t>(k * 40), 4, 0x11});
      const std::string w = std::to_string(window);
      written += write(dir, s.name + "-payloads-" + w, payloads) + write(dir, s.name + "-frames-" + w, frames) +
                 write(dir, s.name + "-mutate-" + w, mutate);
    }
    std::vector<Bytes> frames;
    for (std::size_t i = 0; i < 6; ++i) frames.push_back(lxgtest::make_frame(dg[i].payload));
    Bytes cap = {2};
    const Bytes pcap = lxgtest::make_pcap(frames);
    cap.insert(cap.end(), pcap.begin(), pcap.end());
    written += write(dir, s.name + "-pcap", cap);
  }
  std::printf("make_seeds: %d seeds in %s\n", written, dir.c_str());
  return written > 0 ? 0 : 1;
}
