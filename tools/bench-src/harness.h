// Timing harness for `make bench`: warm-up, repetitions, median. Host only.
//
// A case runs a callable over a whole data set (all frames) once per repetition; the figure
// quoted is the median over repetitions of (elapsed ns / items), so one slow repetition (the
// machine is shared) does not move it. min and max are kept to show the noise.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace lxg::bench {

struct Timing {
  double median_ns = 0;  // per item
  double min_ns = 0;
  double max_ns = 0;
  int repetitions = 0;
};

// Median, min and max of per-item times (sorts them).
inline Timing summarise(std::vector<double>& per_item) {
  std::sort(per_item.begin(), per_item.end());
  Timing t;
  t.repetitions = static_cast<int>(per_item.size());
  t.median_ns = per_item[per_item.size() / 2];
  t.min_ns = per_item.front();
  t.max_ns = per_item.back();
  return t;
}

// Runs `body` (which processes `items` items) `warmup` times untimed, then until both
// `min_reps` repetitions and `min_seconds` have passed; returns per-item figures.
inline Timing time_per_item(const std::function<void()>& body, std::size_t items, int warmup = 2,
                            int min_reps = 15, double min_seconds = 0.3) {
  using clock = std::chrono::steady_clock;
  for (int i = 0; i < warmup; ++i) body();
  std::vector<double> per_item;
  const auto start = clock::now();
  while (static_cast<int>(per_item.size()) < min_reps ||
         std::chrono::duration<double>(clock::now() - start).count() < min_seconds) {
    const auto t0 = clock::now();
    body();
    const auto t1 = clock::now();
    per_item.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                       static_cast<double>(items ? items : 1));
    if (per_item.size() > 2000) break;
  }
  return summarise(per_item);
}

// The same for several bodies compared with one another (lxguard against OpenCV): the bodies
// take turns, one repetition each per round, so a change in the machine's load (it is shared)
// hits all of them alike instead of whichever happened to run at the time.
inline std::vector<Timing> time_interleaved(const std::vector<std::function<void()>>& bodies, std::size_t items,
                                            int warmup = 2, int min_reps = 15, double min_seconds = 0.3) {
  using clock = std::chrono::steady_clock;
  for (int i = 0; i < warmup; ++i)
    for (const auto& b : bodies) b();
  std::vector<std::vector<double>> per_item(bodies.size());
  const auto start = clock::now();
  int rounds = 0;
  while (rounds < min_reps || std::chrono::duration<double>(clock::now() - start).count() < min_seconds) {
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      const auto t0 = clock::now();
      bodies[k]();
      const auto t1 = clock::now();
      per_item[k].push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                            static_cast<double>(items ? items : 1));
    }
    if (++rounds >= 2000) break;
  }
  std::vector<Timing> out;
  for (auto& v : per_item) out.push_back(summarise(v));
  return out;
}

// Keeps the optimiser from deleting a computation whose result is otherwise unused.
template <typename T>
inline void keep(const T& value) {
  asm volatile("" : : "r,m"(value) : "memory");
}

}  // namespace lxg::bench
