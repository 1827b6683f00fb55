#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lxguard/base/fixed.h"
#include "lxguard/base/lidar_time.h"
#include "lxguard/track/tracker.h"

using namespace lxg;

namespace {

Object obj(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t points = 10) {
  Object o;
  o.centroid_mm = {x, y, z};
  o.points = points;
  return o;
}

Tracker make_tracker(std::uint32_t max_disappeared = 5, std::uint32_t radius_mm = 3000) {
  Tracker t;
  TrackerParams p;
  p.max_disappeared = max_disappeared;
  p.match_radius_mm = radius_mm;
  REQUIRE(t.configure(p).is_ok());
  return t;
}

void step(Tracker& t, const std::vector<Object>& objects, std::uint32_t t_us, bool ok = true) {
  REQUIRE(t.update({objects.data(), objects.size()}, t_us, ok).is_ok());
}

const Track* find(const Tracker& t, std::uint32_t id) {
  for (const Track& tr : t.tracks())
    if (tr.id == id) return &tr;
  return nullptr;
}

std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return s >> 8;
}

constexpr std::uint32_t kFrameUs = 100'000;  // 10 Hz

}  // namespace

TEST_CASE("tracker: parameters are validated by name") {
  Tracker t;
  TrackerParams p;
  p.match_radius_mm = 0;
  Status s = t.configure(p);
  CHECK(s.code() == StatusCode::kInvalidArgument);
  CHECK(std::string(s.reason()).find("tracker.gate_mm") != std::string::npos);
  p.match_radius_mm = kMaxMatchRadiusMm + 1;
  CHECK_FALSE(t.configure(p).is_ok());
  p = TrackerParams{};
  p.alpha_q15 = 0;
  CHECK(std::string(t.configure(p).reason()).find("alpha") != std::string::npos);
  p = TrackerParams{};
  p.beta_q15 = kOneQ15 + 1;
  CHECK(std::string(t.configure(p).reason()).find("beta") != std::string::npos);
  p = TrackerParams{};
  p.max_gap_us = kLidarHourUs;
  CHECK(std::string(t.configure(p).reason()).find("max_gap_us") != std::string::npos);
  CHECK(t.configure(TrackerParams{}).is_ok());
  CHECK(t.params().match_radius_mm == 3000);
}

TEST_CASE("tracker: new objects get fresh IDs in object order") {
  Tracker t = make_tracker();
  step(t, {obj(0, 5000, 0), obj(8000, 5000, 0), obj(-8000, 5000, 0)}, 1000);
  REQUIRE(t.tracks().size() == 3);
  CHECK(t.object_ids()[0] == 1);
  CHECK(t.object_ids()[1] == 2);
  CHECK(t.object_ids()[2] == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(t.tracks()[i].id == i + 1);
    CHECK(t.tracks()[i].object == static_cast<std::int32_t>(i));
    CHECK(t.tracks()[i].frames_seen == 1);
    CHECK(t.tracks()[i].dwell_us == 0);
    CHECK(t.tracks()[i].velocity_mm_s == std::array<std::int32_t, 3>{0, 0, 0});
  }
  CHECK(t.tracks()[1].position_mm == std::array<std::int32_t, 3>{8000, 5000, 0});
}

TEST_CASE("tracker: crossing paths where greedy matching would swap the IDs") {
  // Tracks A at x = 0 and B at x = 6000. Next frame: objects p at 5000 and q at 12000.
  // Greedy takes the closest pair first (B-p, 1000) and is left with A-q (12000): total 13000.
  // The optimal assignment is A-p (5000) + B-q (6000) = 11000: each keeps moving right.
  Tracker t = make_tracker(5, 13000);
  step(t, {obj(0, 8000, 0), obj(6000, 8000, 0)}, 0);
  step(t, {obj(12000, 8000, 0), obj(5000, 8000, 0)}, kFrameUs);
  REQUIRE(t.tracks().size() == 2);
  CHECK(t.object_ids()[0] == 2);  // q belongs to B
  CHECK(t.object_ids()[1] == 1);  // p belongs to A
  CHECK(t.tracks()[0].velocity_mm_s[0] == 50'000);
  CHECK(t.tracks()[1].velocity_mm_s[0] == 60'000);
}

TEST_CASE("tracker: assignment is optimal against brute force on random scenes") {
  // Two frames: n tracks made from frame 1, m objects in frame 2. The tracker's matches must
  // have the most in-gate pairs possible and, among those, the least total distance (rounded
  // to mm as the tracker's costs are); checked by enumerating every partial matching.
  std::uint32_t seed = 777;
  const std::uint32_t gate = 3000;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = lcg(seed) % 7;
    const std::size_t m = lcg(seed) % 7;
    std::vector<Object> a, b;
    auto rnd = [&](int span) { return static_cast<std::int32_t>(lcg(seed) % (2 * span + 1)) - span; };
    auto random_object = [&] {
      const std::int32_t x = rnd(4000);  // separate statements: the same scenes on every target
      const std::int32_t y = 8000 + rnd(1000);
      return obj(x, y, rnd(1000));
    };
    for (std::size_t i = 0; i < n; ++i) a.push_back(random_object());
    for (std::size_t j = 0; j < m; ++j) b.push_back(random_object());
    Tracker t = make_tracker(5, gate);
    step(t, a, 0);
    step(t, b, kFrameUs);

    auto dist = [&](std::size_t i, std::size_t j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double d = double(b[j].centroid_mm[k]) - a[i].centroid_mm[k];
        d2 += d * d;
      }
      return d2;
    };
    // Brute force over every injective partial map from tracks to objects.
    int best_count = -1;
    long best_sum = 0;
    std::vector<int> chosen(n, -1);
    std::vector<bool> used(m, false);
    auto recurse = [&](auto&& self, std::size_t i, int count, long sum) -> void {
      if (i == n) {
        if (count > best_count || (count == best_count && sum < best_sum)) {
          best_count = count;
          best_sum = sum;
        }
        return;
      }
      self(self, i + 1, count, sum);
      for (std::size_t j = 0; j < m; ++j) {
        if (used[j] || dist(i, j) > double(gate) * gate) continue;
        used[j] = true;
        self(self, i + 1, count + 1, sum + std::lround(std::sqrt(dist(i, j))));
        used[j] = false;
      }
    };
    recurse(recurse, 0, 0, 0);

    int count = 0;
    long sum = 0;
    std::vector<bool> track_used(n, false);
    for (std::size_t j = 0; j < m; ++j) {
      const std::uint32_t id = t.object_ids()[j];
      REQUIRE(id != 0);
      if (id > n) continue;  // a new track
      REQUIRE_FALSE(track_used[id - 1]);
      track_used[id - 1] = true;
      REQUIRE(dist(id - 1, j) <= double(gate) * gate);
      ++count;
      sum += std::lround(std::sqrt(dist(id - 1, j)));
    }
    INFO("trial " << trial << " n " << n << " m " << m);
    CHECK(count == best_count);
    CHECK(sum == best_sum);
    CHECK(t.tracks().size() == n + m - static_cast<std::size_t>(count));
  }
}

TEST_CASE("tracker: the gate refuses pairs beyond it and accepts one exactly at it") {
  Tracker t = make_tracker(5, 3000);
  step(t, {obj(0, 8000, 0)}, 0);
  step(t, {obj(1800, 10400, 0)}, kFrameUs);  // 3000 mm away (a 3-4-5 triangle)
  CHECK(t.object_ids()[0] == 1);

  Tracker u = make_tracker(5, 3000);
  step(u, {obj(0, 8000, 0)}, 0);
  step(u, {obj(1800, 10401, 0)}, kFrameUs);  // just beyond
  CHECK(u.object_ids()[0] == 2);
  REQUIRE(u.tracks().size() == 2);
  CHECK(u.tracks()[0].object == -1);
  CHECK(u.tracks()[0].missed == 1);
  // Even when it is the only candidate, a far object never takes over a track.
  Tracker v = make_tracker(5, 3000);
  step(v, {obj(0, 8000, 0)}, 0);
  step(v, {obj(20000, 8000, 0)}, kFrameUs);
  CHECK(v.object_ids()[0] == 2);
}

TEST_CASE("tracker: velocity magnitude and sign for constant motion, regular and jittered frames") {
  for (int dir : {+1, -1}) {
    Tracker t = make_tracker();
    std::uint32_t now = 0;
    std::uint32_t seed = 5;
    for (int f = 0; f < 30; ++f) {
      const double s = now / 1e6;
      step(t, {obj(static_cast<std::int32_t>(dir * (-5000 + 1500 * s)), 8000,
                   static_cast<std::int32_t>(300 - 200 * s))},
           now);
      now += 90'000 + lcg(seed) % 20'001;  // 90..110 ms, as a VLP-16 at 10 Hz wanders
    }
    const Track& tr = t.tracks()[0];
    CHECK(t.tracks().size() == 1);
    CHECK(tr.id == 1);
    CHECK(std::abs(tr.velocity_mm_s[0] - dir * 1500) <= 15);
    CHECK(std::abs(tr.velocity_mm_s[1]) <= 15);
    CHECK(std::abs(tr.velocity_mm_s[2] + 200) <= 15);
  }
}

TEST_CASE("tracker: velocity under centroid noise stays within tolerance") {
  Tracker t = make_tracker();
  std::uint32_t seed = 99;
  std::vector<int> errors;
  for (int f = 0; f < 100; ++f) {
    const std::int32_t noise = static_cast<std::int32_t>(lcg(seed) % 61) - 30;  // +-30 mm
    step(t, {obj(-6000 + 120 * f + noise, 8000, 0)}, static_cast<std::uint32_t>(f) * kFrameUs);
    if (f >= 20) errors.push_back(std::abs(t.tracks()[0].velocity_mm_s[0] - 1200));
  }
  CHECK(t.tracks()[0].id == 1);
  CHECK(*std::max_element(errors.begin(), errors.end()) < 150);  // 12% of the speed
  double mean = 0;
  for (int e : errors) mean += e;
  CHECK(mean / errors.size() < 50);
}

TEST_CASE("tracker: time stamps across the top of the hour") {
  Tracker t = make_tracker();
  std::uint32_t now = kLidarHourUs - 250'000;
  for (int f = 0; f < 8; ++f) {
    step(t, {obj(1000 * f, 8000, 0)}, now);  // 1000 mm per 100 ms = 10 m/s
    now = (now + kFrameUs) % kLidarHourUs;
  }
  REQUIRE(t.tracks().size() == 1);
  CHECK(t.tracks()[0].velocity_mm_s[0] == 10'000);
  CHECK(t.tracks()[0].dwell_us == 700'000);
  CHECK(t.tracks()[0].first_seen_t_us == kLidarHourUs - 250'000);

  // A stamp that is not a time past the hour is refused and changes nothing.
  std::vector<Object> none;
  CHECK(t.update({none.data(), 0}, kLidarHourUs, true).code() == StatusCode::kInvalidArgument);
  CHECK(t.tracks()[0].object == 0);
  CHECK(t.tracks()[0].missed == 0);
}

TEST_CASE("tracker: dwell keeps counting past an hour") {
  Tracker t = make_tracker();
  std::uint32_t now = 1234;
  for (int f = 0; f < 40'000; ++f) {  // 4000 s
    step(t, {obj(0, 8000, 0)}, now);
    now = (now + kFrameUs) % kLidarHourUs;
  }
  REQUIRE(t.tracks().size() == 1);
  CHECK(t.tracks()[0].id == 1);
  CHECK(t.tracks()[0].dwell_us == 39'999ull * kFrameUs);
  CHECK(t.tracks()[0].frames_seen == 40'000);
}

TEST_CASE("tracker: occlusion for a few frames, then the same ID at the predicted place") {
  // Two pedestrians; the faster one is hidden for 4 frames (max_disappeared 5) and walks on.
  Tracker t = make_tracker(5, 1500);
  std::uint32_t now = 0;
  auto walker = [](int f) { return -4000 + 400 * f; };  // 4 m/s
  for (int f = 0; f < 20; ++f) {
    std::vector<Object> frame = {obj(3000, 9000, 0)};
    const bool hidden = f >= 8 && f < 12;
    if (!hidden) frame.push_back(obj(walker(f), 7000, 0));
    step(t, frame, now);
    REQUIRE(t.tracks().size() == 2);
    const Track* w = find(t, 2);
    REQUIRE(w != nullptr);
    if (hidden) {
      CHECK(w->object == -1);
      CHECK(w->missed == static_cast<std::uint32_t>(f - 7));
      // While coasting it is reported at its predicted place.
      CHECK(std::abs(w->position_mm[0] - walker(f)) < 50);
    } else {
      CHECK(w->object == 1);
      CHECK(t.object_ids()[1] == 2);
      CHECK(w->missed == 0);
    }
    CHECK(t.object_ids()[0] == 1);
    now += kFrameUs;
  }
  // 1.6 m moved while hidden: matched only because the prediction moved with it (gate 1.5 m).
  CHECK(std::abs(find(t, 2)->velocity_mm_s[0] - 4000) < 100);
}

TEST_CASE("tracker: a track unseen for more than max_disappeared frames is dropped, its ID never reused") {
  Tracker t = make_tracker(3);
  std::uint32_t now = 0;
  step(t, {obj(0, 8000, 0)}, now);
  for (int f = 1; f <= 3; ++f) {
    step(t, {}, now += kFrameUs);
    REQUIRE(t.tracks().size() == 1);
    CHECK(t.tracks()[0].missed == static_cast<std::uint32_t>(f));
  }
  step(t, {}, now += kFrameUs);  // 4th miss > 3
  CHECK(t.tracks().empty());
  step(t, {obj(0, 8000, 0)}, now += kFrameUs);
  CHECK(t.object_ids()[0] == 2);

  // max_disappeared 0: gone on the first miss.
  Tracker u = make_tracker(0);
  step(u, {obj(0, 8000, 0)}, 0);
  step(u, {}, kFrameUs);
  CHECK(u.tracks().empty());
}

TEST_CASE("tracker: frames not fully seen never count as misses") {
  Tracker t = make_tracker(2);
  std::uint32_t now = 0;
  step(t, {obj(0, 8000, 0)}, now);
  for (int f = 0; f < 10; ++f) step(t, {}, now += kFrameUs, false);
  REQUIRE(t.tracks().size() == 1);
  CHECK(t.tracks()[0].missed == 0);
  CHECK(t.tracks()[0].object == -1);
  // Objects in a partial frame still match and still create tracks.
  step(t, {obj(100, 8000, 0), obj(-9000, 8000, 0)}, now += kFrameUs, false);
  CHECK(t.object_ids()[0] == 1);
  CHECK(t.object_ids()[1] == 2);
}

TEST_CASE("tracker: stop and go keeps the ID, the stopped car stays reported") {
  Tracker t = make_tracker();
  std::uint32_t now = 0;
  std::int32_t x = -8000;
  auto run = [&](int frames, std::int32_t step_mm) {
    for (int f = 0; f < frames; ++f) {
      x += step_mm;
      step(t, {obj(x, 6000, -200)}, now += kFrameUs);
      REQUIRE(t.tracks().size() == 1);
      CHECK(t.tracks()[0].id == 1);
      CHECK(t.tracks()[0].object == 0);
      CHECK(t.object_ids()[0] == 1);
    }
  };
  run(15, 500);  // 5 m/s
  CHECK(std::abs(t.tracks()[0].velocity_mm_s[0] - 5000) < 50);
  run(300, 0);   // stalled on the track for 30 s
  CHECK(std::abs(t.tracks()[0].velocity_mm_s[0]) < 5);
  CHECK(t.tracks()[0].position_mm[0] == x);
  run(20, -300);  // backs off at 3 m/s: negative, towards -x
  CHECK(std::abs(t.tracks()[0].velocity_mm_s[0] + 3000) < 50);
  CHECK(t.tracks()[0].frames_seen == 335);
  CHECK(t.tracks()[0].dwell_us == 334ull * kFrameUs);
}

TEST_CASE("tracker: objects entering and leaving") {
  // Three cars cross from left to right one after another, 2 m/s, 2 s apart.
  Tracker t = make_tracker(3, 2000);
  std::uint32_t now = 0;
  std::vector<std::uint32_t> seen_ids;
  for (int f = 0; f < 200; ++f) {
    std::vector<Object> frame;
    for (int car = 0; car < 3; ++car) {
      const int x = -12000 + 200 * (f - 20 * car);
      if (x >= -12000 && x <= 12000) frame.push_back(obj(x, 5000 + 2000 * car, 0));
    }
    step(t, frame, now += kFrameUs);
    for (std::size_t j = 0; j < frame.size(); ++j) {
      const std::uint32_t id = t.object_ids()[j];
      REQUIRE(id != 0);
      if (std::find(seen_ids.begin(), seen_ids.end(), id) == seen_ids.end()) seen_ids.push_back(id);
    }
  }
  CHECK(seen_ids == std::vector<std::uint32_t>{1, 2, 3});  // one ID per car, in order
  CHECK(t.tracks().empty());                               // all left and were dropped
}

TEST_CASE("tracker: more objects than capacity are reported untracked, tracks never evicted") {
  Tracker t = make_tracker(5, 1000);
  std::vector<Object> many;
  for (std::size_t i = 0; i < kMaxTracks; ++i) many.push_back(obj(-12000 + 700 * static_cast<std::int32_t>(i), 8000, 0));
  step(t, many, 0);
  REQUIRE(t.tracks().size() == kMaxTracks);
  CHECK(t.untracked() == 0);

  // All 32 hidden, three new objects far from them: no free slot.
  std::vector<Object> fresh = {obj(0, 20000, 0), obj(5000, 20000, 0), obj(-5000, 20000, 0)};
  step(t, fresh, kFrameUs);
  CHECK(t.tracks().size() == kMaxTracks);
  CHECK(t.untracked() == 3);
  CHECK(t.untracked_total() == 3);
  for (std::size_t j = 0; j < 3; ++j) CHECK(t.object_ids()[j] == 0);
  for (std::size_t i = 0; i < kMaxTracks; ++i) {
    CHECK(t.tracks()[i].id == i + 1);
    CHECK(t.tracks()[i].missed == 1);
  }
  // One of the hidden ones comes back while the new ones stay: it keeps its ID.
  fresh.push_back(many[7]);
  step(t, fresh, 2 * kFrameUs);
  CHECK(t.object_ids()[3] == 8);
  CHECK(t.untracked() == 3);
  CHECK(t.untracked_total() == 6);

  // Once the hidden ones are dropped, the new objects get tracks.
  for (int f = 3; f < 8; ++f) step(t, {fresh[0], fresh[1], fresh[2], many[7]}, static_cast<std::uint32_t>(f) * kFrameUs);
  CHECK(t.tracks().size() == 4);
  CHECK(t.object_ids()[3] == 8);
  CHECK(t.object_ids()[0] == kMaxTracks + 1);
  CHECK(t.object_ids()[1] == kMaxTracks + 2);
  CHECK(t.object_ids()[2] == kMaxTracks + 3);

  // A span longer than kMaxObjects: the rest are counted untracked, nothing is overrun.
  Tracker u = make_tracker(5, 1000);
  std::vector<Object> too_many;
  for (int i = 0; i < 40; ++i) too_many.push_back(obj(-20000 + 1000 * i, 8000, 0));
  step(u, too_many, 0);
  CHECK(u.tracks().size() == kMaxObjects);
  CHECK(u.untracked() == 40 - kMaxObjects);
  CHECK(u.object_ids().size() == kMaxObjects);
}

TEST_CASE("tracker: IDs are never reused; exhausting them refuses new tracks") {
  Tracker t(0xFFFF'FFFEu);
  REQUIRE(t.configure(TrackerParams{}).is_ok());
  step(t, {obj(0, 8000, 0), obj(5000, 8000, 0), obj(-5000, 8000, 0)}, 0);
  CHECK(t.object_ids()[0] == 0xFFFF'FFFEu);
  CHECK(t.object_ids()[1] == 0xFFFF'FFFFu);
  CHECK(t.object_ids()[2] == 0);
  CHECK(t.ids_exhausted());
  CHECK(t.untracked() == 1);
  // The tracks that have IDs keep being tracked.
  step(t, {obj(100, 8000, 0), obj(5100, 8000, 0)}, kFrameUs);
  CHECK(t.object_ids()[0] == 0xFFFF'FFFEu);
  CHECK(t.object_ids()[1] == 0xFFFF'FFFFu);

  // reset() drops the tracks but not the ID counter.
  Tracker u;
  REQUIRE(u.configure(TrackerParams{}).is_ok());
  step(u, {obj(0, 8000, 0), obj(5000, 8000, 0)}, 0);
  u.reset();
  CHECK(u.tracks().empty());
  step(u, {obj(0, 8000, 0)}, kFrameUs);
  CHECK(u.object_ids()[0] == 3);
  CHECK(u.tracks()[0].dwell_us == 0);
  CHECK(u.next_id() == 4);
}

TEST_CASE("tracker: objects without points are matched on x and z, y kept") {
  Tracker t = make_tracker(5, 1000);
  step(t, {obj(0, 8000, 500)}, 0);
  // A point-less box (y reported 0) near the track in x and z: same track, y untouched.
  step(t, {obj(100, 0, 500, 0)}, kFrameUs);
  REQUIRE(t.tracks().size() == 1);
  CHECK(t.object_ids()[0] == 1);
  CHECK(t.tracks()[0].position_mm[1] == 8000);
  CHECK(t.tracks()[0].velocity_mm_s[0] == 1000);
  CHECK(t.tracks()[0].velocity_mm_s[1] == 0);
  // A track born without y takes the first y it sees, and y does not enter its distance before.
  Tracker u = make_tracker(5, 1000);
  step(u, {obj(0, 0, 0, 0)}, 0);
  CHECK_FALSE(u.tracks()[0].y_known);
  step(u, {obj(50, 12000, 0)}, kFrameUs);
  CHECK(u.object_ids()[0] == 1);
  CHECK(u.tracks()[0].y_known);
  CHECK(u.tracks()[0].position_mm[1] == 12000);
  CHECK(u.tracks()[0].velocity_mm_s[1] == 0);
}

TEST_CASE("tracker: long gaps restart the velocity instead of inventing one") {
  Tracker t = make_tracker(5, 3000);
  step(t, {obj(0, 8000, 0)}, 0);
  step(t, {obj(100, 8000, 0)}, kFrameUs);
  CHECK(t.tracks()[0].velocity_mm_s[0] == 1000);
  step(t, {obj(2000, 8000, 0)}, kFrameUs + 2'500'000, false);  // 2.5 s later (> max_gap_us)
  REQUIRE(t.object_ids()[0] == 1);
  CHECK(t.tracks()[0].velocity_mm_s[0] == 0);
  CHECK(t.tracks()[0].position_mm[0] == 2000);
  step(t, {obj(2150, 8000, 0)}, 2 * kFrameUs + 2'500'000);
  CHECK(t.tracks()[0].velocity_mm_s[0] == 1500);
  // Two frames with the same stamp: no division by zero, the position restarts.
  step(t, {obj(2160, 8000, 0)}, 2 * kFrameUs + 2'500'000);
  CHECK(t.tracks()[0].position_mm[0] == 2160);
}

TEST_CASE("tracker: velocity from a real VLP-16's packet time stamps, also shifted across the hour") {
  // recording.bin: 1000 real 1206-byte payloads; the time stamp is the u32 LE at byte 1200.
  // A frame every 75 packets (~0.1 s) gives the real timing jitter; the motion is synthetic.
  std::FILE* f = std::fopen("../shared/data/vlp16/vlp16-go/recording.bin", "rb");
  REQUIRE(f != nullptr);
  std::vector<std::uint8_t> bytes(1000 * 1206);
  const std::size_t got = std::fread(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  REQUIRE(got == bytes.size());
  std::vector<std::uint32_t> stamps;
  for (std::size_t p = 0; p < 1000; p += 75) stamps.push_back(load_le32(&bytes[p * 1206 + 1200]));
  REQUIRE(stamps.size() == 14);
  REQUIRE(stamps.front() == 2'666'163'099u);

  for (std::uint32_t shift : {0u, kLidarHourUs - 2'666'163'099u - 500'000u}) {
    Tracker t = make_tracker();
    bool wrapped = false;
    std::uint32_t prev = 0;
    for (std::size_t k = 0; k < stamps.size(); ++k) {
      const std::uint32_t now = static_cast<std::uint32_t>((std::uint64_t{stamps[k]} + shift) % kLidarHourUs);
      if (k > 0 && now < prev) wrapped = true;
      prev = now;
      const double s = (stamps[k] - stamps[0]) / 1e6;
      step(t, {obj(static_cast<std::int32_t>(std::lround(-3000 + 2345 * s)),
                   static_cast<std::int32_t>(std::lround(9000 - 500 * s)), 100)},
           now);
    }
    CHECK(wrapped == (shift != 0));
    REQUIRE(t.tracks().size() == 1);
    CHECK(std::abs(t.tracks()[0].velocity_mm_s[0] - 2345) <= 3);
    CHECK(std::abs(t.tracks()[0].velocity_mm_s[1] + 500) <= 3);
    CHECK(t.tracks()[0].velocity_mm_s[2] == 0);
    CHECK(t.tracks()[0].dwell_us == stamps.back() - stamps.front());
  }
}

TEST_CASE("tracker: the growing-memory start and the manoeuvre restart (schedule)") {
  // A walker at 1.2 m/s along x with +-40 mm of centroid scatter (alternating), 10 Hz.
  auto run = [](bool schedule, std::vector<std::int32_t>* vx) {
    Tracker t;
    TrackerParams p;
    p.schedule = schedule;
    REQUIRE(t.configure(p).is_ok());
    for (int i = 0; i < 40; ++i) {
      const std::int32_t x = i < 25 ? 120 * i : 120 * 24;  // stops at frame 25
      const std::int32_t noise = (i % 2 ? 40 : -40);
      step(t, {obj(x + noise, 8000, 0)}, static_cast<std::uint32_t>(i) * 100000u);
      REQUIRE(t.tracks().size() == 1);
      vx->push_back(t.tracks()[0].velocity_mm_s[0]);
    }
  };
  std::vector<std::int32_t> two_point, scheduled;
  run(false, &two_point);
  run(true, &scheduled);
  // The two-point start reads the scatter as speed (2000 mm/s at frame 1) and is still off
  // at frame 3; the fit is within 0.2 m/s from frame 4 on.
  CHECK(std::abs(two_point[3] - 1200) > 200);
  for (int i = 4; i < 25; ++i) CHECK(std::abs(scheduled[static_cast<std::size_t>(i)] - 1200) <= 200);
  // A car at 8 m/s stopping at once (a residual of 0.8 m per sweep): the restart brings the
  // estimate down faster than the steady gains.
  auto car = [](bool schedule) {
    Tracker t;
    TrackerParams p;
    p.schedule = schedule;
    REQUIRE(t.configure(p).is_ok());
    std::int32_t sum_abs = 0;
    for (int i = 0; i < 30; ++i) {
      const std::int32_t x = i < 15 ? 800 * i : 800 * 14;
      step(t, {obj(x, 8000, 0)}, static_cast<std::uint32_t>(i) * 100000u);
      if (i >= 17 && i < 25) sum_abs += std::abs(t.tracks()[0].velocity_mm_s[0]);
    }
    return sum_abs;
  };
  CHECK(car(true) < car(false) / 2);
  TrackerParams bad;
  bad.manoeuvre_mm = 200000;
  Tracker t;
  CHECK(std::string(t.configure(bad).reason()).find("manoeuvre") != std::string::npos);
}

namespace {
Object box_obj(std::array<std::int32_t, 6> b, std::uint32_t points) {
  Object o;
  o.bbox_mm = b;
  for (std::size_t a = 0; a < 3; ++a) {
    o.size_mm[a] = b[a + 3] - b[a];
    o.centroid_mm[a] = (b[a] + b[a + 3]) / 2;
  }
  o.points = points;
  return o;
}
}  // namespace

TEST_CASE("tracker: a vehicle cut at the CR's edge keeps its speed from the free edge (schedule)") {
  // A car 4.4 m long at 8 m/s along +x enters a CR whose edge is x = 0: until it is all in,
  // the box is [0, front] and its centroid moves at half the speed.
  auto run = [](std::uint32_t size_change_mm) {
    Tracker t;
    TrackerParams p;
    p.schedule = true;
    p.size_change_mm = size_change_mm;
    REQUIRE(t.configure(p).is_ok());
    std::vector<std::int32_t> vx;
    for (int i = 0; i < 14; ++i) {
      const std::int32_t front = 400 + 800 * i;
      const std::int32_t back = front - 4400 < 0 ? 0 : front - 4400;
      step(t, {box_obj({back, 8000, -1700, front, 9800, -300}, 200)}, static_cast<std::uint32_t>(i) * kFrameUs);
      REQUIRE(t.tracks().size() == 1);
      vx.push_back(t.tracks()[0].velocity_mm_s[0]);
    }
    return vx;
  };
  const std::vector<std::int32_t> edge = run(150), centroid = run(0);
  for (std::size_t i = 1; i < edge.size(); ++i) CHECK(std::abs(edge[i] - 8000) <= 500);
  CHECK(std::abs(centroid[3] - 8000) > 2000);  // the centroid alone reads half the speed
  TrackerParams bad;
  bad.size_change_mm = 200000;
  Tracker t;
  CHECK(std::string(t.configure(bad).reason()) == "tracker.size_change_mm: must be 0..100000");
}

TEST_CASE("tracker: a fragment inside a confirmed track's box joins its object; a similar body does not") {
  // A person walking +x at 1 m/s, seen whole for 4 frames, then cut by a post into a large and
  // a small part (both inside the box the track predicts).
  auto person = [](int i) -> std::array<std::int32_t, 6> {
    const std::int32_t x = 100 * i;
    return {x, 8000, -1700, x + 500, 8400, 0};
  };
  auto run = [&](std::uint32_t slack_mm, std::uint32_t small_points, ObjectList* last, bool whole = false) {
    Tracker t;
    TrackerParams p;
    p.schedule = true;
    p.fragment_slack_mm = slack_mm;
    REQUIRE(t.configure(p).is_ok());
    for (int i = 0; i < 8; ++i) {
      ObjectList list;
      const auto b = person(i);
      if (i < 4) {
        list.push_back(box_obj(b, 100)).ignore();
      } else {
        list.push_back(box_obj({b[0], b[1], b[2], whole ? b[3] : b[0] + 300, b[4], b[5]}, whole ? 100 : 60)).ignore();
        list.push_back(box_obj({b[0] + 380, b[1], b[2], b[3], b[4], b[5]}, small_points)).ignore();
      }
      REQUIRE(t.update(&list, static_cast<std::uint32_t>(i) * kFrameUs).is_ok());
      REQUIRE(t.object_ids().size() == list.size());
      *last = list;
    }
    return t.tracks().size();
  };
  ObjectList last;
  CHECK(run(150, 30, &last) == 1);  // the fragment joined: one object, one track
  REQUIRE(last.size() == 1);
  CHECK(last[0].points == 90);
  CHECK(last[0].bbox_mm[0] == 700);
  CHECK(last[0].bbox_mm[3] == 1200);
  CHECK(last[0].size_mm[0] == 500);
  CHECK(last[0].centroid_mm[0] == (850 * 60 + 1140 * 30 + 45) / 90);  // point-weighted, rounded
  CHECK(run(0, 30, &last) == 2);    // the rule off: the fragment is a track of its own
  CHECK(last.size() == 2);
  CHECK(run(150, 60, &last) == 2);  // two parts of equal weight: a group splitting, kept apart
  // A small object inside the box of a host seen whole completes nothing: kept apart.
  CHECK(run(150, 30, &last, true) == 2);
  CHECK(last.size() == 2);
  // The const-span update never merges.
  Tracker t;
  TrackerParams p;
  p.schedule = true;
  REQUIRE(t.configure(p).is_ok());
  for (int i = 0; i < 6; ++i) {
    const auto b = person(i);
    std::vector<Object> v = {box_obj(b, 100)};
    if (i >= 4) v.push_back(box_obj({b[0] + 380, b[1], b[2], b[3], b[4], b[5]}, 30));
    step(t, v, static_cast<std::uint32_t>(i) * kFrameUs);
  }
  CHECK(t.object_ids().size() == 2);
}

TEST_CASE("tracker: two people merging into one object, then parting, keep their IDs (schedule)") {
  // A and B walk +x at 1 m/s, abreast 0.7 m apart in y (boxes 0.4 m wide): seen apart for 8
  // frames, as one object over both for 10 (longer than max_disappeared), then apart again.
  auto box_at = [](int i, std::int32_t y) -> std::array<std::int32_t, 6> {
    const std::int32_t x = 100 * i;
    return {x, y, -1700, x + 500, y + 400, 0};
  };
  auto run = [&](std::uint32_t split_min_sep_mm, std::vector<std::size_t>* objects_in_merge) {
    Tracker t;
    TrackerParams p;
    p.schedule = true;
    p.split_min_sep_mm = split_min_sep_mm;
    REQUIRE(t.configure(p).is_ok());
    std::uint32_t id_a = 0, id_b = 0;
    for (int i = 0; i < 26; ++i) {
      ObjectList list;
      const auto a = box_at(i, 8000), b = box_at(i, 8700);
      const bool merged = i >= 8 && i < 18;
      if (merged) {
        list.push_back(box_obj({a[0], a[1], a[2], a[3], b[4], a[5]}, 200)).ignore();
      } else {
        list.push_back(box_obj(a, 100)).ignore();
        list.push_back(box_obj(b, 100)).ignore();
      }
      REQUIRE(t.update(&list, static_cast<std::uint32_t>(i) * kFrameUs).is_ok());
      REQUIRE(t.object_ids().size() == list.size());
      if (merged) {
        objects_in_merge->push_back(list.size());
        for (const Track& tr : t.tracks()) {  // coasting through: the velocity is kept
          CHECK(std::abs(tr.velocity_mm_s[0] - 1000) <= 150);
          CHECK(std::abs(tr.velocity_mm_s[1]) <= 150);
        }
      }
      if (i == 7) {
        id_a = t.object_ids()[0];
        id_b = t.object_ids()[1];
      }
    }
    // After the merge: object 0 is A, object 1 is B.
    return std::vector<std::uint32_t>{id_a, id_b, t.object_ids()[0], t.object_ids()[1]};
  };
  std::vector<std::size_t> sizes;
  const std::vector<std::uint32_t> ids = run(300, &sizes);
  CHECK(ids[0] != ids[1]);
  CHECK(ids[2] == ids[0]);
  CHECK(ids[3] == ids[1]);
  for (std::size_t n : sizes) CHECK(n == 2);  // the merge is reported as two objects
  std::vector<std::size_t> off_sizes;
  const std::vector<std::uint32_t> off = run(0, &off_sizes);  // the rule off: B's track dies
  CHECK(off[3] != off[1]);
  for (std::size_t n : off_sizes) CHECK(n == 1);
}

TEST_CASE("tracker: a merge is not split for a young track or an object of few returns (schedule)") {
  // As above, but B was seen in only 4 frames before the merge (a piece of clutter followed for
  // a moment), or the merged object has only 12 returns: one object, no new one made up.
  auto run = [](int first_b, std::uint32_t merged_points) {
    Tracker t;
    TrackerParams p;
    p.schedule = true;
    REQUIRE(t.configure(p).is_ok());
    std::size_t most = 0;
    for (int i = 0; i < 12; ++i) {
      ObjectList list;
      const std::int32_t x = 100 * i;
      if (i >= 8) {
        list.push_back(box_obj({x, 8000, -1700, x + 500, 9100, 0}, merged_points)).ignore();
      } else {
        list.push_back(box_obj({x, 8000, -1700, x + 500, 8400, 0}, 100)).ignore();
        if (i >= first_b) list.push_back(box_obj({x, 8700, -1700, x + 500, 9100, 0}, 100)).ignore();
      }
      REQUIRE(t.update(&list, static_cast<std::uint32_t>(i) * kFrameUs).is_ok());
      if (i >= 8 && list.size() > most) most = list.size();
    }
    return most;
  };
  CHECK(run(0, 200) == 2);  // the control: split
  CHECK(run(4, 200) == 1);  // B seen in 4 frames only
  CHECK(run(0, 12) == 1);   // too few returns for two
}

TEST_CASE("tracker: a car starting from the CR's edge takes its speed from its front (schedule)") {
  // A car waits with its rear outside the CR (y_min = 3000), front at 4700, then drives off at
  // 2 m/s^2 along +y for 1 s and on at 2 m/s: the box is [3000, front], growing 10..200 mm a
  // sweep (under size_change_mm), and its returns crowd at its near side, so the centroid moves
  // at a third of the front's speed.
  auto run = [](bool cr_known) {
    Tracker t;
    TrackerParams p;
    p.schedule = true;
    p.cr_known = cr_known;
    p.cr_mm = {-12500, 3000, -1700, 12500, 14000, 2300};
    REQUIRE(t.configure(p).is_ok());
    std::int32_t worst = 0;
    for (int i = 0; i < 40; ++i) {
      const int moving = i < 10 ? 0 : i - 10;  // sweeps since it started
      const std::int32_t front = moving <= 10 ? 4700 + 10 * moving * moving : 5700 + 200 * (moving - 10);
      Object o = box_obj({-900, 3000, -1700, 900, front, -300}, 300);
      o.centroid_mm[1] = 3000 + (front - 3000) / 3;
      ObjectList list;
      list.push_back(o).ignore();
      REQUIRE(t.update(&list, static_cast<std::uint32_t>(i) * kFrameUs).is_ok());
      REQUIRE(t.tracks().size() == 1);
      if (moving >= 20) worst = std::max(worst, std::abs(t.tracks()[0].velocity_mm_s[1] - 2000));
    }
    return worst;
  };
  CHECK(run(true) <= 300);  // from the front edge: within 0.3 m/s, 1 s after the acceleration
  CHECK(run(false) > 800);  // from the centroid: a third of the speed
}

TEST_CASE("tracker: a lone large residual barely moves the velocity; two in a row are a manoeuvre (schedule)") {
  // A person at 1 m/s along +x; in sweep 12 a mixed pixel drags the centroid 600 mm ahead.
  auto run = [](bool stop) {
    Tracker t;
    TrackerParams p;
    p.schedule = true;
    REQUIRE(t.configure(p).is_ok());
    std::vector<std::int32_t> vx;
    for (int i = 0; i < 24; ++i) {
      std::int32_t x = 100 * i;
      if (stop && i >= 12) x = 1200;  // or it stops dead there
      if (!stop && i == 12) x += 600;
      step(t, {obj(x, 8000, -1000, 100)}, static_cast<std::uint32_t>(i) * kFrameUs);
      REQUIRE(t.tracks().size() == 1);
      vx.push_back(t.tracks()[0].velocity_mm_s[0]);
    }
    return vx;
  };
  const std::vector<std::int32_t> outlier = run(false);
  for (int i = 12; i < 24; ++i) CHECK(std::abs(outlier[static_cast<std::size_t>(i)] - 1000) <= 450);
  const std::vector<std::int32_t> stopped = run(true);
  for (int i = 18; i < 24; ++i) CHECK(std::abs(stopped[static_cast<std::size_t>(i)]) <= 250);
}
