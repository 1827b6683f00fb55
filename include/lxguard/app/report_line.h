// One JSON line per frame report, exactly as `lxguard run` prints it (ARCHITECTURE.md, JSON
// Lines), written into a fixed buffer with no heap, so that the node's console and the host CLI
// print the same bytes from the same code: the emulated node can be compared with the host line
// by line (tools/lib/report_json.h wraps this for the CLI).
//
//   {"frame":N,"t_us":T,"state":"monitor","alarm":false,"alarm_state":"clear",
//    ["fault":"...","fault_reason":"...",] "coverage_pct":P,"cr_points":C,
//    ["gated_points":G,"isolated_points":I,] "lost_packets":L,"rpm":R,"components":K,
//    "objects_dropped":D,"background":{"mode":"golden","learned":false,"range_gate":false,
//    "updates":U,"last_update_t_us":T},["calibration":{"sweeps":S,"issue":"none"
//    [,"failed_frame":F]},] "objects":[{"id":1,"box_px":[x,y,w,h],"bbox_mm":[...],
//    "centroid_mm":[x,y,z],"size_mm":[w,l,h],"velocity_mm_s":[vx,vy,vz],"points":n
//    [,"dwell_ms":d]}],"coasting":[{"id":2,"centroid_mm":[...],"velocity_mm_s":[...],
//    "unseen_frames":u}]}
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/app/pipeline.h"

namespace lxg {

// Longest frame line: about 700 bytes of fixed fields and a fault reason, at most 340 per object
// (kMaxObjects) and 130 per coasting track (kMaxTracks), all numbers at their widest.
inline constexpr std::size_t kFrameLineMaxBytes = 1024 + 340 * kMaxObjects + 130 * kMaxTracks;

// Appends JSON pieces to a caller's buffer, always NUL-terminated. Past the capacity it keeps
// nothing more and remembers it (overflowed()): a cut line is never mistaken for a whole one.
class JsonWriter {
 public:
  JsonWriter(char* buffer, std::size_t capacity);
  void raw(const char* text);                 // as it is (keys, punctuation)
  void string(const char* text);              // quoted, with " \ and control characters escaped
  void u64(std::uint64_t v);
  void i64(std::int64_t v);
  void boolean(bool v) { raw(v ? "true" : "false"); }
  // "key": the key quoted, then a colon (with a leading comma unless first)
  void key(const char* name, bool first = false);

  const char* c_str() const { return buffer_; }
  std::size_t size() const { return size_; }
  bool overflowed() const { return overflowed_; }
  void clear();

 private:
  void put(char c);
  char* buffer_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  bool overflowed_ = false;
};

// Writes the frame's line (no newline) after whatever `out` already holds.
void write_frame_report_json(const FrameReport& r, JsonWriter* out);

}  // namespace lxg
