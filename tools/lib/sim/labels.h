// Ground-truth labels: per frame, the targets inside the CR that the sensor actually sees.
//
// Frame contract (what `lxguard eval` lines pipeline frames up with):
// - A frame is one pass of the rotation through the FoV window [fov_start, fov_end) (default
//   [27000, 9000) cdeg: 270 -> 360/0 -> 90 deg, the half facing +y). A firing belongs to the
//   window when its azimuth, interpolated as REFERENCE.md section 1 says (block azimuth +
//   step x time offset / block duration, integer cdeg rounded down), lies in it.
// - The capture starts with the rotation exactly at fov_end, so the first window it reaches is
//   complete; frame N is the N-th complete window, counted from 0. The capture ends one packet
//   after the last window ends (a firing outside closes it). --frames N gives frames 0..N-1.
// - t_us is the lidar timestamp (us past the hour) of the first packet with a firing in the
//   window, t_end_us that of the last one: the same rule as `lxguard run`'s t_us. Match
//   pipeline frames to label frames by t_us (equal, or within half a frame period if a
//   pipeline counts a boundary packet differently), not only by index.
// - A target is listed when at least min_points of its returns (distinct points: a dual-return
//   duplicate counts once) decode inside the CR (inclusive, decoded coordinates rounded to mm)
//   and in the window. Occlusion, dropouts and pass-through are those of the rays.
// - bbox_mm: the target's true geometry while it was scanned (union of its parts' boxes at
//   every packet that hit it), clipped to the CR, in the sensor frame: what eval matches in x
//   and z. hits_bbox_mm: the extent of the counted points. velocity_mm_s: true velocity at the
//   mean time of its points, sensor frame. Targets are listed by id; ids are stable for the
//   whole capture and never reused (a pedestrian who lies down keeps its id and becomes
//   class lying_person).
#pragma once

#include <cstdint>
#include <map>
#include <ostream>
#include <vector>

#include "tools/lib/sim/geometry.h"
#include "tools/lib/sim/targets.h"

namespace lxg::sim {

struct CrMm {
  std::int32_t x0 = -12500, x1 = 12500, y0 = 3000, y1 = 14000, z0 = -1700, z1 = 2300;
  bool valid() const { return x0 < x1 && y0 < y1 && z0 < z1; }
  bool contains(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return x >= x0 && x <= x1 && y >= y0 && y <= y1 && z >= z0 && z <= z1;
  }
  Aabb metres() const;
};

struct FovCdeg {
  std::int32_t start = 27000, end = 9000;
  // Width of [start, end) in cdeg (config.h: end may be 36000, [0, 36000) is the full turn).
  std::int32_t span() const {
    const std::int32_t d = ((end - start) % 36000 + 36000) % 36000;
    return d == 0 ? 36000 : d;
  }
};

class LabelBook {
 public:
  // targets: looked up by id for class and velocity; sensor_from_scene rotates velocities.
  LabelBook(const CrMm& cr, int min_points, const std::vector<Target>* targets,
            const Mat3& sensor_from_scene, std::ostream* out);

  // The packet with timestamp ts_us has a firing in window w (w >= 0, in increasing order).
  void touch(int w, std::uint32_t ts_us);
  // A decoded return in window w inside the CR.
  void point(int w, std::int32_t owner, std::int32_t x_mm, std::int32_t y_mm, std::int32_t z_mm,
             double t_s);
  // The geometry of target `owner` (sensor frame, metres, already clipped) at a packet where
  // some of its points counted in window w.
  void geometry(int w, std::int32_t owner, const Aabb& box_m);
  // Writes the open frame (the capture ended after it).
  void finish();

  int frames_written() const { return written_; }
  std::uint64_t labelled_targets() const { return labelled_; }

 private:
  struct Acc {
    int points = 0;
    std::int32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    Aabb geom;
    double sum_t = 0;
  };
  void flush();
  void open(int w);

  CrMm cr_;
  int min_points_;
  std::map<std::int32_t, const Target*> by_id_;
  Mat3 rot_;
  std::ostream* out_;
  int current_ = -1;
  std::uint32_t first_ts_ = 0, last_ts_ = 0;
  int packets_ = 0, cr_points_ = 0;
  std::map<std::int32_t, Acc> acc_;
  int written_ = 0;
  std::uint64_t labelled_ = 0;
};

}  // namespace lxg::sim
