// The JSON line writer of the node's console and `lxguard run` (lxguard/app/report_line.h).
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/app/report_line.h"

TEST_CASE("report line: numbers, escapes, keys, and a cut line is never taken for whole") {
  char buf[128];
  lxg::JsonWriter w(buf, sizeof buf);
  w.raw("{");
  w.key("a", true);
  w.u64(0);
  w.key("b");
  w.u64(18446744073709551615ull);
  w.key("c");
  w.i64(-9223372036854775807ll - 1);
  w.key("d");
  w.string("say \"hi\"\\\n\x01");
  w.key("e");
  w.boolean(false);
  w.raw("}");
  CHECK(!w.overflowed());
  CHECK(std::string(w.c_str()) ==
        R"({"a":0,"b":18446744073709551615,"c":-9223372036854775808,"d":"say \"hi\"\\\u000a\u0001","e":false})");
  CHECK(w.size() == std::string(w.c_str()).size());

  char tiny[8];
  lxg::JsonWriter t(tiny, sizeof tiny);
  t.string("a long string");
  CHECK(t.overflowed());
  CHECK(t.size() == 7);
  CHECK(std::string(t.c_str()).size() == 7);
  t.clear();
  CHECK(!t.overflowed());
  CHECK(t.size() == 0);
}

TEST_CASE("report line: a frame report with the most objects and tracks fits kFrameLineMaxBytes") {
  lxg::FrameReport r;
  r.frame = 4294967295u;
  r.t_us = 3599999999u;
  r.fault = lxg::FaultCode::kOverload;
  r.fault_reason = "frame: more CR points than the frame buffer holds";
  std::vector<lxg::Object> objects(lxg::kMaxObjects);
  std::vector<std::uint32_t> ids(lxg::kMaxObjects);
  std::vector<lxg::Track> tracks(lxg::kMaxTracks);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    objects[i].box_x = objects[i].box_y = objects[i].box_w = objects[i].box_h = 65535;
    objects[i].points = 4294967295u;
    objects[i].bbox_mm = {INT32_MIN, INT32_MIN, INT32_MIN, INT32_MIN, INT32_MIN, INT32_MIN};
    objects[i].centroid_mm = objects[i].size_mm = {INT32_MIN, INT32_MIN, INT32_MIN};
    ids[i] = 4000000000u + static_cast<std::uint32_t>(i);
  }
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    tracks[i].id = 4000000000u + static_cast<std::uint32_t>(i);
    tracks[i].position_mm = tracks[i].velocity_mm_s = {INT32_MIN, INT32_MIN, INT32_MIN};
    tracks[i].dwell_us = UINT64_MAX;
    tracks[i].missed = 4294967295u;
    tracks[i].object = i % 2 ? -1 : static_cast<std::int32_t>(i);
  }
  r.objects = lxg::Span<const lxg::Object>(objects.data(), objects.size());
  r.object_ids = lxg::Span<const std::uint32_t>(ids.data(), ids.size());
  r.tracks = lxg::Span<const lxg::Track>(tracks.data(), tracks.size());
  std::vector<char> buf(lxg::kFrameLineMaxBytes);
  lxg::JsonWriter w(buf.data(), buf.size());
  lxg::write_frame_report_json(r, &w);
  CHECK(!w.overflowed());
  CHECK(std::string(w.c_str()).back() == '}');
}
