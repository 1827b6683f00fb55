// kernel-bench: the detection chain (raster + detect_components, 160 x 160, the paper's
// settings) over simulated crossing frames, for timing on the host and for counting ARM
// instructions under qemu-arm (tools/kernel-bench/count-arm-instructions, `make kernel-count`).
//
//   kernel-bench write FILE [FRAMES]   simulate the background and FRAMES frames into FILE
//   kernel-bench run FILE REPS         run the chain REPS times over every frame of FILE
//
// The frame file: u32 count, then for the background and each frame: u32 npoints and
// (i32 x_mm, i32 y_mm, i32 z_mm) per point, little-endian.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "lxguard/image/detect.h"
#include "lxguard/image/raster.h"
#include "tools/kernel-bench/scene.h"

using namespace lxg;

namespace {

using Frame = std::vector<Point>;

bool write_frames(const char* path, int nframes) {
  std::mt19937 rng(99);  // the same frames as opencv-ref bench
  std::vector<Frame> frames = {ref::scan_scene(ref::background_scene(), rng)};
  for (int i = 0; i < nframes; ++i)
    frames.push_back(ref::scan_scene(ref::crossing_scene(rng, i % 3, i % 4 == 3 ? 1 : 0), rng));
  std::FILE* f = std::fopen(path, "wb");
  if (!f) return false;
  auto put = [f](std::uint32_t v) {
    std::uint8_t b[4] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                         static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
    std::fwrite(b, 1, 4, f);
  };
  put(static_cast<std::uint32_t>(frames.size()));
  for (const Frame& fr : frames) {
    put(static_cast<std::uint32_t>(fr.size()));
    for (const Point& p : fr) {
      put(static_cast<std::uint32_t>(p.x_mm));
      put(static_cast<std::uint32_t>(p.y_mm));
      put(static_cast<std::uint32_t>(p.z_mm));
    }
  }
  return std::fclose(f) == 0;
}

bool read_frames(const char* path, std::vector<Frame>* frames) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return false;
  bool ok = true;
  auto get = [&]() -> std::uint32_t {
    std::uint8_t b[4] = {};
    ok = ok && std::fread(b, 1, 4, f) == 4;
    return static_cast<std::uint32_t>(b[0] | (b[1] << 8) | (b[2] << 16)) | (static_cast<std::uint32_t>(b[3]) << 24);
  };
  const std::uint32_t n = get();
  for (std::uint32_t i = 0; ok && i < n && i < 100000; ++i) {
    Frame fr(get());
    for (Point& p : fr) {
      p.x_mm = static_cast<std::int32_t>(get());
      p.y_mm = static_cast<std::int32_t>(get());
      p.z_mm = static_cast<std::int32_t>(get());
    }
    frames->push_back(std::move(fr));
  }
  std::fclose(f);
  return ok && frames->size() >= 2;
}

std::uint8_t g_raw[160 * 160];
GaussianScratch g_gaussian;
Background g_background;
DetectScratch g_scratch;

int run(const char* path, int reps) {
  std::vector<Frame> frames;
  if (!read_frames(path, &frames)) {
    std::fprintf(stderr, "kernel-bench: cannot read frames from %s\n", path);
    return 2;
  }
  const RasterMap map;  // the paper's CR at 160 x 160
  const DetectParams params;
  const ImageView raw{g_raw, 160, 160, 160};
  const Frame& bg = frames[0];
  if (!raster_points(Span<const Point>(bg.data(), bg.size()), map, 34, raw).is_ok() ||
      !background_from_raw(raw, &g_background, &g_gaussian).is_ok() ||
      !background_prepare(&g_background, params.threshold).is_ok())
    return 1;
  std::size_t points = 0, components = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r)
    for (std::size_t i = 1; i < frames.size(); ++i) {
      // The measured work: one frame from CR points to components.
      ComponentList out;
      (void)raster_points(Span<const Point>(frames[i].data(), frames[i].size()), map, 34, raw);
      (void)detect_components(ConstImageView(raw), &g_background, params, &g_scratch, &out);
      points += frames[i].size();
      components += out.size();
    }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(reps) * static_cast<double>(frames.size() - 1);
  if (reps > 0)
    std::printf("%zu frames x %d: mean %.0f CR points, %.2f components, %.2f us/frame\n",
                frames.size() - 1, reps, static_cast<double>(points) / n, static_cast<double>(components) / n, us / n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && !std::strcmp(argv[1], "write")) return write_frames(argv[2], argc > 3 ? std::atoi(argv[3]) : 60) ? 0 : 1;
  if (argc == 4 && !std::strcmp(argv[1], "run")) return run(argv[2], std::atoi(argv[3]));
  std::fprintf(stderr, "usage: kernel-bench write FILE [FRAMES] | run FILE REPS\n");
  return 2;
}
