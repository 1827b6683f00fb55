// Per-packet cost of the ingest path (vlp16 decode + Cartesian + pose + crop + sweep), for the
// benchmark issue to fold into `make bench`. Not built by `make`; by hand:
// CAPTURE (optional 4th argument) defaults to the veloview capture (indoor, 0.5-24 m).
//   host:  g++ -std=c++20 -O2 -Iinclude -I. tests/bench/ingest_cost.cpp src/{capture,geom,net,status,sweep,vlp16}.cpp -o /tmp/ingest_cost
//          /tmp/ingest_cost CONFIG PACKETS REPEAT [CAPTURE]     (prints ns/packet)
//   ARM:   arm-linux-gnueabihf-g++ -std=c++20 -O2 -mcpu=cortex-a5 -mfpu=vfpv4-d16 -mfloat-abi=hard -static ... -o /tmp/ingest_cost_arm
//          qemu-arm -cpu cortex-a7 -d in_asm,exec,nochain -D log /tmp/ingest_cost_arm CONFIG N 1
//          instructions per packet = (count(N=1000) - count(N=0)) / 1000, summing each executed
//          block's instruction count from the in_asm listing.
// CONFIG: paper (FoV 270..90, the paper's CR), paper-pose (the same with a mounting pose),
// fov-only (the paper's FoV, no crop), full (whole circle, no crop: what `lxguard decode` does).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "lxguard/ingest/sweep.h"
#include "tests/support/lidar_test_data.h"

using namespace lxg;

static Point g_points[kMaxFramePoints];
static Sweep g_sweep;

int main(int argc, char** argv) {
  const char* config = argc > 1 ? argv[1] : "paper";
  const std::size_t packets = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 1000;
  const int repeat = argc > 3 ? std::atoi(argv[3]) : 20;
  const auto payloads = lxgtest::data_payloads(argc > 4 ? argv[4] : lxgtest::kVeloview);
  if (payloads.empty()) return 1;
  SweepConfig cfg;
  if (!std::strcmp(config, "full")) {
    cfg.fov = FovWindow::full();
    cfg.crop = CropBox::everything();
  } else if (!std::strcmp(config, "fov-only")) {
    cfg.crop = CropBox::everything();  // the paper's FoV, every point kept: the store-bound case
  } else if (!std::strcmp(config, "paper-pose")) {
    const double rot[3] = {1.0, -2.0, 5.0};
    const std::int32_t tr[3] = {0, 0, 1500};
    cfg.pose = *make_pose(rot, tr);
  }
  if (!g_sweep.configure(cfg, Span<Point>(g_points))) return 1;
  std::uint64_t points = 0, frames = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < repeat; ++r) {
    for (std::size_t i = 0; i < packets && i < payloads.size(); ++i) {
      const FeedResult fr = g_sweep.feed(ByteSpan(payloads[i].data(), payloads[i].size()));
      if (fr.frame) {
        points += fr.frame->points.size();
        ++frames;
      }
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
  const double n = static_cast<double>(packets) * repeat;
  std::printf("%s: %zu packets x %d: %.0f ns/packet (%.0f packets/s), %llu frames, %llu CR points\n", config, packets,
              repeat, n ? ns / n : 0.0, n ? n / (ns * 1e-9) : 0.0, static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(points));
  return 0;
}
