// Object-level scoring: each labelled target against the objects the node reported, one to one
// per sweep, then the multi-object tracking figures (CLEAR MOT: MOTA, MOTP; IDF1 of Ristani et
// al. 2016; ID switches, fragmentations) and the speed error against the simulator's true
// velocities. The frame metrics (eval_metrics.h) ask "was something seen?"; these ask "was each
// target seen as one object, followed by one ID, at the right speed?".
//
// Matching per sweep. A (target, object) pair is eligible when their 3D boxes overlap once the
// object's box is grown by kMatchSlackMm on every side (the VLP-16's scatter and the 2 mm
// rounding put surface points a few cm outside the true geometry); an object without points
// (objects.h: no y) is compared in x and z only. Among eligible pairs, the one-to-one
// assignment with the most pairs and then the least total distance between box centres in the
// ground plane (x, y; x, z for an object without y) is taken (Hungarian method). One object
// covering two targets matches one of them: the other is a miss, which is what a merge is.
//   GT: labelled target-sweeps; FN: targets unmatched; FP: objects unmatched.
//   ID switch: a target matched to a tracked object whose track id differs from the one it was
//   last matched to (untracked objects, id 0, neither switch nor count as a track).
//   Fragmentation: a target matched, then unmatched in one or more of its labelled sweeps, then
//   matched again.
//   MOTA = 1 - (FN + FP + IDSW) / GT; MOTP = mean centre distance of the matched pairs (mm).
//   IDF1 = 2 IDTP / (GT + DT), DT the objects reported; IDTP the matched pairs of the best
//   one-to-one map between target ids and track ids over the whole run (max co-occurrence).
// Speed error: |estimate - truth| of the horizontal velocity vector (x, y; x only for an object
// without y), over matched pairs whose track is settled (seen in at least 5 sweeps: its velocity
// has had time to converge), in mm/s; median and 95th percentile. For summing runs, a histogram
// of 50 mm/s bins (the last collects everything from 5 m/s up).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace lxg::tools {

inline constexpr std::int32_t kMatchSlackMm = 150;
inline constexpr std::uint32_t kSettledFrames = 5;
inline constexpr int kSpeedHistBinMmS = 50;
inline constexpr std::size_t kSpeedHistBins = 101;  // 0..5 m/s in 50 mm/s, then >= 5 m/s

struct ObjTarget {
  std::uint32_t id = 0;
  std::string cls;
  std::array<std::int32_t, 6> bbox_mm{};  // x_min, y_min, z_min, x_max, y_max, z_max
  std::array<std::int32_t, 3> velocity_mm_s{};
};

struct ObjReported {
  std::uint32_t track_id = 0;  // 0: untracked
  std::array<std::int32_t, 6> bbox_mm{};
  bool has_y = true;           // false: an object without points (no y)
  bool settled = false;        // its track was seen in >= kSettledFrames sweeps
  std::array<std::int32_t, 3> velocity_mm_s{};  // the track's estimate
};

struct ObjFrame {
  std::vector<ObjTarget> targets;
  std::vector<ObjReported> objects;
};

struct ObjClassFigures {
  std::uint64_t gt = 0, matched = 0, id_switches = 0;
  std::vector<double> speed_error_mm_s;
};

struct ObjectMetrics {
  std::uint64_t gt = 0, dt = 0, matched = 0, id_switches = 0, fragmentations = 0, idtp = 0;
  double distance_sum_mm = 0;
  std::vector<double> speed_error_mm_s;
  std::array<std::uint64_t, kSpeedHistBins> speed_hist{};
  std::map<std::string, ObjClassFigures> classes;

  std::uint64_t fn() const { return gt - matched; }
  std::uint64_t fp() const { return dt - matched; }
  // NaN where the denominator is 0.
  double recall() const;
  double precision() const;
  double mota() const;
  double motp_mm() const;
  double idf1() const;
};

// p in [0, 1] of the samples (linear between ranks); NaN without samples.
double percentile(std::vector<double> v, double p);

// Whether a target and an object may be matched (above), and their distance.
bool eligible(const ObjTarget& t, const ObjReported& o);
double centre_distance_mm(const ObjTarget& t, const ObjReported& o);

// Per frame: index of the object matched to each target, -1 for none (the rule above).
std::vector<int> match_frame(const ObjFrame& f);

ObjectMetrics object_metrics(const std::vector<ObjFrame>& frames);

// Minimum-cost one-to-one assignment on a rows x cols matrix (rectangular allowed): for each row
// the column it gets, -1 for none. Pairs with cost >= kNoPair are never assigned; among the rest,
// the most pairs first, then the least total cost.
inline constexpr double kNoPair = 1e18;
std::vector<int> min_cost_assignment(const std::vector<std::vector<double>>& cost, std::size_t cols);

}  // namespace lxg::tools
