// Object metrics: see tools/lib/object_metrics.h for the rules.
#include "tools/lib/object_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace lxg::tools {

namespace {
double ratio(double num, double den) { return den == 0 ? std::numeric_limits<double>::quiet_NaN() : num / den; }

// Square Hungarian method (potentials, shortest augmenting paths), O(n^3): col_of_row.
std::vector<int> hungarian_square(const std::vector<std::vector<double>>& a) {
  const std::size_t n = a.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<std::size_t> p(n + 1, 0), way(n + 1, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[j0] = true;
      const std::size_t i0 = p[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a[i0 - 1][j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (std::size_t j = 1; j <= n; ++j)
    if (p[j] != 0) col_of_row[p[j] - 1] = static_cast<int>(j - 1);
  return col_of_row;
}

bool intervals_meet(std::int32_t a0, std::int32_t a1, std::int32_t b0, std::int32_t b1) {
  return a0 <= b1 && b0 <= a1;
}
}  // namespace

std::vector<int> min_cost_assignment(const std::vector<std::vector<double>>& cost, std::size_t cols) {
  const std::size_t rows = cost.size();
  std::vector<int> out(rows, -1);
  if (rows == 0 || cols == 0) return out;
  // A refused pair costs more than every allowed pair together, so the optimum has the most
  // allowed pairs first; refused pairs are dropped afterwards.
  double total = 0;
  for (const auto& r : cost)
    for (std::size_t j = 0; j < cols; ++j)
      if (r[j] < kNoPair) total += r[j];
  const double big = total + 1;
  const std::size_t n = std::max(rows, cols);
  std::vector<std::vector<double>> a(n, std::vector<double>(n, big));
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j)
      if (cost[i][j] < kNoPair) a[i][j] = cost[i][j];
  const std::vector<int> c = hungarian_square(a);
  for (std::size_t i = 0; i < rows; ++i) {
    const int j = c[i];
    if (j >= 0 && static_cast<std::size_t>(j) < cols && cost[i][static_cast<std::size_t>(j)] < kNoPair) out[i] = j;
  }
  return out;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double rank = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (rank - static_cast<double>(lo));
}

bool eligible(const ObjTarget& t, const ObjReported& o) {
  const std::int32_t s = kMatchSlackMm;
  for (int a = 0; a < 3; ++a) {
    if (a == 1 && !o.has_y) continue;
    if (!intervals_meet(t.bbox_mm[a], t.bbox_mm[a + 3], o.bbox_mm[a] - s, o.bbox_mm[a + 3] + s)) return false;
  }
  return true;
}

double centre_distance_mm(const ObjTarget& t, const ObjReported& o) {
  const int second = o.has_y ? 1 : 2;  // y, or z when the object has no y
  const double dx = (t.bbox_mm[0] + t.bbox_mm[3]) / 2.0 - (o.bbox_mm[0] + o.bbox_mm[3]) / 2.0;
  const double d2 = (t.bbox_mm[second] + t.bbox_mm[second + 3]) / 2.0 - (o.bbox_mm[second] + o.bbox_mm[second + 3]) / 2.0;
  return std::hypot(dx, d2);
}

std::vector<int> match_frame(const ObjFrame& f) {
  std::vector<std::vector<double>> cost(f.targets.size(), std::vector<double>(f.objects.size(), kNoPair));
  for (std::size_t i = 0; i < f.targets.size(); ++i)
    for (std::size_t j = 0; j < f.objects.size(); ++j)
      if (eligible(f.targets[i], f.objects[j])) cost[i][j] = centre_distance_mm(f.targets[i], f.objects[j]);
  return min_cost_assignment(cost, f.objects.size());
}

ObjectMetrics object_metrics(const std::vector<ObjFrame>& frames) {
  ObjectMetrics m;
  std::map<std::uint32_t, std::uint32_t> last_track;   // target id -> track id last matched
  std::map<std::uint32_t, bool> seen, in_gap;          // fragmentation state per target id
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint64_t> together;  // (target, track)
  for (const ObjFrame& f : frames) {
    m.gt += f.targets.size();
    m.dt += f.objects.size();
    const std::vector<int> match = match_frame(f);
    for (std::size_t i = 0; i < f.targets.size(); ++i) {
      const ObjTarget& t = f.targets[i];
      ObjClassFigures& c = m.classes[t.cls];
      ++c.gt;
      if (match[i] < 0) {
        if (seen[t.id]) in_gap[t.id] = true;
        continue;
      }
      const ObjReported& o = f.objects[static_cast<std::size_t>(match[i])];
      ++m.matched;
      ++c.matched;
      m.distance_sum_mm += centre_distance_mm(t, o);
      if (in_gap[t.id]) ++m.fragmentations;
      seen[t.id] = true;
      in_gap[t.id] = false;
      if (o.track_id != 0) {
        const auto it = last_track.find(t.id);
        if (it != last_track.end() && it->second != o.track_id) {
          ++m.id_switches;
          ++c.id_switches;
        }
        last_track[t.id] = o.track_id;
        ++together[{t.id, o.track_id}];
      }
      if (o.track_id != 0 && o.settled) {
        const double ex = o.velocity_mm_s[0] - t.velocity_mm_s[0];
        const double ey = o.has_y ? o.velocity_mm_s[1] - t.velocity_mm_s[1] : 0.0;
        const double err = std::hypot(ex, ey);
        m.speed_error_mm_s.push_back(err);
        c.speed_error_mm_s.push_back(err);
        const auto bin = static_cast<std::size_t>(err / kSpeedHistBinMmS);
        ++m.speed_hist[std::min(bin, kSpeedHistBins - 1)];
      }
    }
  }
  // IDTP: the best one-to-one map of target ids to track ids by sweeps spent together.
  std::vector<std::uint32_t> tids, hids;
  {
    std::set<std::uint32_t> ts, hs;
    for (const auto& [k, n] : together) {
      ts.insert(k.first);
      hs.insert(k.second);
    }
    tids.assign(ts.begin(), ts.end());
    hids.assign(hs.begin(), hs.end());
  }
  std::map<std::uint32_t, std::size_t> hcol;
  for (std::size_t j = 0; j < hids.size(); ++j) hcol[hids[j]] = j;
  std::map<std::uint32_t, std::size_t> trow;
  for (std::size_t i = 0; i < tids.size(); ++i) trow[tids[i]] = i;
  std::uint64_t most = 0;
  for (const auto& [k, n] : together) most = std::max(most, n);
  // Every pair is allowed (never together: weight 0), so the optimum is the heaviest map.
  std::vector<std::vector<double>> cost(tids.size(), std::vector<double>(hids.size(), static_cast<double>(most)));
  for (const auto& [k, n] : together) cost[trow[k.first]][hcol[k.second]] = static_cast<double>(most - n);
  const std::vector<int> best = min_cost_assignment(cost, hids.size());
  for (std::size_t i = 0; i < tids.size(); ++i)
    if (best[i] >= 0) m.idtp += together[{tids[i], hids[static_cast<std::size_t>(best[i])]}];
  return m;
}

double ObjectMetrics::recall() const { return ratio(static_cast<double>(matched), static_cast<double>(gt)); }
double ObjectMetrics::precision() const { return ratio(static_cast<double>(matched), static_cast<double>(dt)); }
double ObjectMetrics::mota() const {
  return gt == 0 ? std::numeric_limits<double>::quiet_NaN()
                 : 1.0 - static_cast<double>(fn() + fp() + id_switches) / static_cast<double>(gt);
}
double ObjectMetrics::motp_mm() const { return ratio(distance_sum_mm, static_cast<double>(matched)); }
double ObjectMetrics::idf1() const { return ratio(2.0 * static_cast<double>(idtp), static_cast<double>(gt + dt)); }

}  // namespace lxg::tools
