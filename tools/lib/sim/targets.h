// Targets: the things the detector must find (pedestrians, cyclists, cars, vans, motorbikes,
// wheelchairs, a person lying on the track, small objects), their shapes built from primitives
// and their motion along timed paths.
//
// A target's path is a list of keyframes; between two keyframes it moves in a straight line at
// constant speed with the heading of the first (a turn is two keyframes at the same time). It
// does not exist before its first keyframe nor, unless hold_end, after its last one. Shapes are
// articulated where it shows to a lidar: walkers swing their legs and arms with the distance
// walked, cyclists pedal.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "tools/lib/sim/geometry.h"

namespace lxg::sim {

enum class TargetClass : std::uint8_t {
  kPedestrian,
  kCyclist,
  kCar,
  kVan,
  kMotorbike,
  kWheelchair,
  kLyingPerson,
  kSmallObject,
};
// The label's "class" string: pedestrian, cyclist, car, van, motorbike, wheelchair,
// lying_person, small_object.
const char* class_name(TargetClass c);

struct Keyframe {
  double t_s;
  double x, y;        // m, scene frame
  double heading;     // rad from +x, counter-clockwise (forward = (cos, sin))
  double dist_m;      // distance travelled so far (drives the gait)
};

// Size and colours of one target (reflectivity 0..100, or > 100 for retro-reflectors).
struct Look {
  double length = 0.3, width = 0.3, height = 0.3;  // m
  double refl_body = 30, refl_top = 30, refl_legs = 30, refl_head = 30;
  bool round = false;  // small object: a cylinder instead of a box
};

struct Pose {
  double x, y, heading, dist_m;
  double vx, vy;  // m/s
};

struct Target {
  std::int32_t id = 0;
  TargetClass cls = TargetClass::kPedestrian;
  Look look;
  std::vector<Keyframe> path;
  bool hold_end = false;  // stays at its last pose after the path ends (stalled, dropped, lying)
  double lie_down_s = std::numeric_limits<double>::infinity();  // a pedestrian lies down then

  bool pose_at(double t_s, Pose* out) const;
  TargetClass class_at(double t_s) const;
  // Radius around the pose position that holds every part (for culling).
  double bound_radius() const;
  // Appends the posed primitives (owner = id). support_z: the surface it stands on.
  void emit(double t_s, const Pose& pose, double support_z, std::vector<Prim>* out) const;
};

// Builds a path leg by leg: walk/drive to points at a speed, wait, turn.
class PathBuilder {
 public:
  PathBuilder(double t_s, double x, double y, double heading);
  PathBuilder& go_to(double x, double y, double speed_m_s);
  PathBuilder& wait(double seconds);
  PathBuilder& face(double heading);
  double time() const { return t_; }
  double x() const { return x_; }
  double y() const { return y_; }
  std::vector<Keyframe> build() const;

 private:
  std::vector<Keyframe> k_;
  double t_, x_, y_, h_, d_;
};

// A vehicle on a straight lane with car following: it accelerates to its speed, optionally
// stops at a stop line for a while (or for good: a stalled car), and never closes within
// `gap_m` of the vehicle ahead (the previous call's result, passed as `leader`).
struct LaneRun {
  double x0, y0;          // lane start (vehicle centre)
  double heading;         // lane direction
  double length_m;        // lane end
  double enter_s;         // time it enters at the start
  double speed_m_s;
  double vehicle_length_m;
  double stop_at_m = -1;  // centre position of the stop along the lane, < 0: no stop
  double stop_s = 0;      // how long (infinity: stalls there for good)
  double until_s = 1e9;   // horizon: a vehicle still on the lane then stays where it is
};
// The path of one vehicle; *holds is set when it does not reach the lane end (it stalled, or
// queues behind a stalled vehicle at the horizon) and must keep its last pose.
std::vector<Keyframe> drive_lane(const LaneRun& run, const Target* leader, bool* holds,
                                 double gap_m = 2.0);

}  // namespace lxg::sim
