#include "tools/lib/replay.h"

#include <fstream>
#include <iterator>

#include "lxguard/ingest/capture.h"

namespace lxg::tools {

bool load_capture_frames(const std::string& path, std::vector<ReplayFrame>* out, std::string* error) {
  out->clear();
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CaptureReader reader;
  Status s = reader.open(ByteSpan(bytes.data(), bytes.size()));
  if (!s) {
    *error = path + ": " + s.reason();
    return false;
  }
  CaptureRecord rec;
  while ((s = reader.next(&rec))) {
    if (rec.snapped) {
      *error = path + ": frame " + std::to_string(out->size()) + " was cut short by the capture (snap length)";
      return false;
    }
    out->push_back(ReplayFrame{std::vector<std::uint8_t>(rec.data.begin(), rec.data.end()), rec.timestamp_ns});
  }
  if (s.code() != StatusCode::kNotFound) {
    *error = path + ": " + s.reason();
    return false;
  }
  if (out->empty()) {
    *error = path + ": no Ethernet frames in the capture";
    return false;
  }
  return true;
}

std::vector<std::uint64_t> replay_schedule_us(const std::vector<ReplayFrame>& frames, const ReplayPace& pace) {
  std::vector<std::uint64_t> at;
  if (frames.empty() || pace.loops == 0) return at;
  // Recorded offsets from the first frame, never going backwards.
  std::vector<std::uint64_t> rec_ns(frames.size(), 0);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const std::uint64_t dt = frames[i].timestamp_ns > frames[i - 1].timestamp_ns
                                 ? frames[i].timestamp_ns - frames[i - 1].timestamp_ns : 0;
    rec_ns[i] = rec_ns[i - 1] + dt;
  }
  const std::uint64_t mean_ns = frames.size() > 1 ? rec_ns.back() / (frames.size() - 1) : 0;
  at.reserve(frames.size() * pace.loops);
  std::uint64_t extra_us = 0;
  for (std::uint32_t loop = 0; loop < pace.loops; ++loop) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::size_t n = at.size();
      if (pace.gap_after > 0 && n == pace.gap_after) extra_us += std::uint64_t{pace.gap_ms} * 1000;
      double t_us;
      if (pace.rate_pps > 0) {
        t_us = static_cast<double>(n) * 1e6 / pace.rate_pps;
      } else {
        const double loop_ns = static_cast<double>(rec_ns.back() + mean_ns) * loop;
        t_us = (loop_ns + static_cast<double>(rec_ns[i])) / 1000.0 / pace.speed;
      }
      at.push_back(static_cast<std::uint64_t>(t_us + 0.5) + extra_us);
    }
  }
  return at;
}

}  // namespace lxg::tools
