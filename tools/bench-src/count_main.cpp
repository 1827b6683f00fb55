// bench-count: runs one stage of the bench workload REPS times, for exact instruction counts.
//
//   bench-count CAPTURE CONFIG_BLOB STAGE REPS [MAX_FRAMES]
//
// Built static for arm-linux-gnueabihf (build/arm-linux/bench-count) and counted by
// tools/arm-icount under qemu-arm: the setup (reading the capture, one pipeline run to derive
// each stage's inputs) is the same for every REPS, so count(REPS = n) - count(REPS = 0) is
// exactly n passes of the stage. The config is the firmware's binary blob (`lxguard config
// --blob`, or the host bench's --blob), decoded by the core as the board decodes it.
// Prints one line: "stage=S reps=N items=I frames=F check=C", C one bit of the stage results
// (enough to keep the work alive; one digit, so that printing costs the same for every REPS).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "tools/bench-src/workload.h"

namespace {

bool read_all(const char* path, std::vector<std::uint8_t>* out) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return false;
  std::uint8_t buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out->insert(out->end(), buf, buf + n);
  const bool ok = !std::ferror(f);
  std::fclose(f);
  return ok;
}

int usage() {
  std::fprintf(stderr, "usage: bench-count CAPTURE CONFIG_BLOB STAGE REPS [MAX_FRAMES]\nstages:");
  for (std::size_t i = 0; i < lxg::bench::kStageCount; ++i)
    std::fprintf(stderr, " %s", lxg::bench::stage_info(static_cast<lxg::bench::Stage>(i)).key);
  std::fprintf(stderr, "\n");
  return 2;
}

bool parse_count(const char* text, long max, long* out) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*text == '\0' || *end != '\0' || v < 0 || v > max) return false;
  *out = v;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lxg::bench;
  if (argc < 5 || argc > 6) return usage();
  Stage stage;
  long reps = 0, max_frames = 0;
  if (!find_stage(argv[3], &stage)) {
    std::fprintf(stderr, "bench-count: unknown stage '%s'\n", argv[3]);
    return usage();
  }
  if (!parse_count(argv[4], 1000000, &reps) || (argc == 6 && !parse_count(argv[5], 1000000, &max_frames))) {
    std::fprintf(stderr, "bench-count: REPS and MAX_FRAMES must be whole numbers\n");
    return 2;
  }
  std::vector<std::uint8_t> capture, blob;
  if (!read_all(argv[1], &capture)) {
    std::fprintf(stderr, "bench-count: %s: cannot read\n", argv[1]);
    return 2;
  }
  if (!read_all(argv[2], &blob)) {
    std::fprintf(stderr, "bench-count: %s: cannot read\n", argv[2]);
    return 2;
  }
  lxg::Config config;
  const lxg::Status st = lxg::decode_config_blob(lxg::ByteSpan(blob.data(), blob.size()), &config);
  if (!st) {
    std::fprintf(stderr, "bench-count: %s: %s\n", argv[2], st.reason());
    return 2;
  }
  static Workload work;  // several MB
  std::string error;
  if (!work.load(capture, config, &error) || !work.prepare(static_cast<std::size_t>(max_frames), &error)) {
    std::fprintf(stderr, "bench-count: %s: %s\n", argv[1], error.c_str());
    return 1;
  }
  std::uint64_t result = 0;
  for (long k = 0; k < reps; ++k) result += work.run(stage);
  std::printf("stage=%s reps=%ld items=%zu frames=%zu check=%d\n", stage_info(stage).key, reps,
              work.items(stage), work.frames(stage), static_cast<int>(result & 1u));
  return 0;
}
