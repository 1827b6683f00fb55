#include "tools/lib/sim/targets.h"

#include <algorithm>
#include <cmath>

namespace lxg::sim {

const char* class_name(TargetClass c) {
  switch (c) {
    case TargetClass::kPedestrian: return "pedestrian";
    case TargetClass::kCyclist: return "cyclist";
    case TargetClass::kCar: return "car";
    case TargetClass::kVan: return "van";
    case TargetClass::kMotorbike: return "motorbike";
    case TargetClass::kWheelchair: return "wheelchair";
    case TargetClass::kLyingPerson: return "lying_person";
    case TargetClass::kSmallObject: return "small_object";
  }
  return "unknown";
}

bool Target::pose_at(double t_s, Pose* out) const {
  if (path.empty() || t_s < path.front().t_s) return false;
  const Keyframe& last = path.back();
  if (t_s >= last.t_s) {
    if (t_s > last.t_s && !hold_end) return false;
    *out = {last.x, last.y, last.heading, last.dist_m, 0, 0};
    return true;
  }
  auto it = std::upper_bound(path.begin(), path.end(), t_s,
                             [](double t, const Keyframe& k) { return t < k.t_s; });
  const Keyframe& a = *(it - 1);
  const Keyframe& b = *it;
  const double dt = b.t_s - a.t_s;
  const double f = dt > 0 ? (t_s - a.t_s) / dt : 1.0;
  out->x = a.x + (b.x - a.x) * f;
  out->y = a.y + (b.y - a.y) * f;
  out->heading = a.heading;
  out->dist_m = a.dist_m + (b.dist_m - a.dist_m) * f;
  out->vx = dt > 0 ? (b.x - a.x) / dt : 0;
  out->vy = dt > 0 ? (b.y - a.y) / dt : 0;
  return true;
}

TargetClass Target::class_at(double t_s) const {
  if (cls == TargetClass::kPedestrian && t_s >= lie_down_s) return TargetClass::kLyingPerson;
  return cls;
}

double Target::bound_radius() const {
  switch (cls) {
    case TargetClass::kPedestrian: return 1.2;  // may lie down: 1.75 m along its heading
    case TargetClass::kLyingPerson: return 1.2;
    case TargetClass::kWheelchair: return 0.8;
    case TargetClass::kSmallObject: return 0.5 * std::hypot(look.length, look.width) + 0.05;
    default: return 0.5 * std::hypot(look.length, look.width) + 0.3;
  }
}

namespace {

// Places parts given in the target's frame: u forward, v to the left, w up from its support.
struct Placer {
  const Pose& p;
  double z0;
  std::int32_t id;
  std::vector<Prim>* out;
  double c = std::cos(p.heading), s = std::sin(p.heading);

  Vec3 at(double u, double v, double w) const { return {p.x + u * c - v * s, p.y + u * s + v * c, z0 + w}; }
  void box(double u, double v, double w_lo, double w_hi, double len, double wid, double refl,
           double pass = 0) const {
    out->push_back(make_box(at(u, v, 0.5 * (w_lo + w_hi)), {len, wid, w_hi - w_lo}, p.heading,
                            Material{refl, pass, 0}, id));
  }
  void sphere(double u, double v, double w, double r, double refl) const {
    out->push_back(make_sphere(at(u, v, w), r, Material{refl, 0, 0}, id));
  }
  void cylinder(double u, double v, double w_lo, double w_hi, double r, double refl) const {
    out->push_back(make_cylinder(at(u, v, w_lo), r, w_hi - w_lo, Material{refl, 0, 0}, id));
  }
};

void walker(const Placer& P, const Look& k, double speed) {
  const double H = k.height, sh = k.width;
  const double phase = 2 * kPi * P.p.dist_m / 1.5;  // one gait cycle per 1.5 m
  const double swing = 0.11 * std::min(1.0, speed / 1.2) * std::sin(phase);
  const double leg = 0.47 * H;
  P.box(swing, 0.1, 0, leg, 0.16, 0.15, k.refl_legs);
  P.box(-swing, -0.1, 0, leg, 0.16, 0.15, k.refl_legs);
  P.box(0, 0, leg, 0.80 * H, 0.26, sh, k.refl_body);
  P.box(-0.8 * swing, 0.5 * sh + 0.05, 0.47 * H, 0.80 * H, 0.09, 0.09, k.refl_body);
  P.box(0.8 * swing, -0.5 * sh - 0.05, 0.47 * H, 0.80 * H, 0.09, 0.09, k.refl_body);
  P.cylinder(0, 0, 0.80 * H, H - 0.2, 0.06, k.refl_head);
  P.sphere(0, 0, H - 0.115, 0.115, k.refl_head);
}

void lying(const Placer& P, const Look& k) {
  const double L = std::max(1.2, k.height - 0.2);
  P.box(-0.1, 0, 0, 0.22, L, 0.45, k.refl_body);
  P.sphere(0.5 * L + 0.02, 0, 0.11, 0.11, k.refl_head);
}

void wheel(const Placer& P, double u, double v, double d, double wid, double refl, double pass) {
  P.box(u, v, 0, d, d, wid, refl, pass);
}

void cyclist(const Placer& P, const Look& k) {
  const double crank = 0.09 * std::sin(2 * kPi * P.p.dist_m / 4.5);
  wheel(P, 0.52, 0, 0.68, 0.04, 12, 0.45);
  wheel(P, -0.52, 0, 0.68, 0.04, 12, 0.45);
  P.box(0, 0, 0.5, 0.75, 0.9, 0.05, k.refl_top);      // frame
  P.box(0.45, 0, 0.95, 1.0, 0.05, 0.55, k.refl_top);  // handlebar
  P.box(-0.05 + crank, 0.12, 0.25, 0.95, 0.13, 0.13, k.refl_legs);
  P.box(-0.05 - crank, -0.12, 0.25, 0.95, 0.13, 0.13, k.refl_legs);
  P.box(0.02, 0, 0.95, 1.5, 0.35, 0.4, k.refl_body);
  P.box(0.3, 0, 1.1, 1.2, 0.35, 0.5, k.refl_body);  // arms to the bars
  P.sphere(0.12, 0, k.height - 0.12, 0.12, k.refl_head);
}

void plates(const Placer& P, double L) {
  P.box(0.5 * L + 0.01, 0, 0.38, 0.5, 0.02, 0.52, 185);
  P.box(-0.5 * L - 0.01, 0, 0.38, 0.5, 0.02, 0.52, 185);
}

void car(const Placer& P, const Look& k) {
  const double L = k.length, W = k.width, H = k.height;
  for (double u : {0.5 * L - 0.8, -0.5 * L + 0.8})
    for (double v : {0.5 * W - 0.16, -0.5 * W + 0.16}) wheel(P, u, v, 0.62, 0.22, 4, 0);
  P.box(0, 0, 0.25, 0.87, L, W, k.refl_body);
  P.box(-0.05 * L, 0, 0.87, H - 0.06, 0.5 * L, W - 0.14, 9, 0.5);  // windows: mostly glass
  P.box(-0.05 * L, 0, H - 0.06, H, 0.45 * L, W - 0.18, k.refl_body);  // roof
  plates(P, L);
}

void van(const Placer& P, const Look& k) {
  const double L = k.length, W = k.width, H = k.height;
  for (double u : {0.5 * L - 0.85, -0.5 * L + 0.95})
    for (double v : {0.5 * W - 0.17, -0.5 * W + 0.17}) wheel(P, u, v, 0.66, 0.22, 4, 0);
  P.box(-0.45, 0, 0.3, H, L - 0.9, W, k.refl_body);                 // cargo box
  P.box(0.5 * L - 0.45, 0, 0.3, 1.15, 0.9, W, k.refl_body);         // bonnet
  P.box(0.5 * L - 0.55, 0, 1.15, H - 0.35, 0.7, W - 0.1, 9, 0.5);  // windscreen
  plates(P, L);
}

void motorbike(const Placer& P, const Look& k) {
  wheel(P, 0.7, 0, 0.62, 0.12, 5, 0.1);
  wheel(P, -0.7, 0, 0.62, 0.12, 5, 0.1);
  P.box(0.05, 0, 0.3, 0.85, 1.1, 0.38, k.refl_top);  // engine, tank, seat
  P.box(-0.05, 0, 0.55, 0.85, 0.55, 0.62, k.refl_legs);  // legs astride
  P.box(-0.15, 0, 0.85, 1.45, 0.34, 0.42, k.refl_body);
  P.box(0.2, 0, 1.05, 1.15, 0.4, 0.55, k.refl_body);  // arms
  P.sphere(-0.05, 0, k.height - 0.15, 0.15, k.refl_head);
  P.box(1.07, 0, 0.35, 0.47, 0.02, 0.2, 185);  // plate
}

void wheelchair(const Placer& P, const Look& k) {
  for (double v : {0.31, -0.31}) wheel(P, -0.1, v, 0.6, 0.04, 15, 0.5);
  for (double v : {0.22, -0.22}) P.box(0.3, v, 0, 0.12, 0.12, 0.04, 15);
  P.box(0, 0, 0.47, 0.53, 0.45, 0.45, 20);         // seat
  P.box(-0.25, 0, 0.53, 0.98, 0.05, 0.42, 20);     // backrest
  P.box(0.02, 0, 0.53, 0.67, 0.42, 0.36, k.refl_legs);  // thighs
  P.box(0.25, 0, 0.08, 0.53, 0.12, 0.32, k.refl_legs);  // shins
  P.box(-0.12, 0, 0.62, 1.18, 0.26, 0.4, k.refl_body);
  P.sphere(-0.1, 0, 1.30, 0.11, k.refl_head);
}

void small_object(const Placer& P, const Look& k) {
  if (k.round)
    P.cylinder(0, 0, 0, k.height, 0.5 * k.length, k.refl_body);
  else
    P.box(0, 0, 0, k.height, k.length, k.width, k.refl_body);
}

}  // namespace

void Target::emit(double t_s, const Pose& pose, double support_z, std::vector<Prim>* out) const {
  const Placer P{pose, support_z, id, out};
  const double speed = std::hypot(pose.vx, pose.vy);
  switch (class_at(t_s)) {
    case TargetClass::kPedestrian: walker(P, look, speed); break;
    case TargetClass::kLyingPerson: lying(P, look); break;
    case TargetClass::kCyclist: cyclist(P, look); break;
    case TargetClass::kCar: car(P, look); break;
    case TargetClass::kVan: van(P, look); break;
    case TargetClass::kMotorbike: motorbike(P, look); break;
    case TargetClass::kWheelchair: wheelchair(P, look); break;
    case TargetClass::kSmallObject: small_object(P, look); break;
  }
}

PathBuilder::PathBuilder(double t_s, double x, double y, double heading)
    : t_(t_s), x_(x), y_(y), h_(heading), d_(0) {
  k_.push_back({t_, x_, y_, h_, d_});
}

PathBuilder& PathBuilder::go_to(double x, double y, double speed_m_s) {
  const double dist = std::hypot(x - x_, y - y_);
  if (dist < 1e-9 || speed_m_s <= 0) return *this;
  face(std::atan2(y - y_, x - x_));
  t_ += dist / speed_m_s;
  d_ += dist;
  x_ = x;
  y_ = y;
  k_.push_back({t_, x_, y_, h_, d_});
  return *this;
}

PathBuilder& PathBuilder::wait(double seconds) {
  if (seconds <= 0) return *this;
  t_ += seconds;
  k_.push_back({t_, x_, y_, h_, d_});
  return *this;
}

PathBuilder& PathBuilder::face(double heading) {
  if (heading == h_) return *this;
  h_ = heading;
  // The keyframe at the corner takes the new heading (the leg that starts there).
  if (!k_.empty() && k_.back().t_s == t_)
    k_.back().heading = h_;
  else
    k_.push_back({t_, x_, y_, h_, d_});
  return *this;
}

std::vector<Keyframe> PathBuilder::build() const { return k_; }

std::vector<Keyframe> drive_lane(const LaneRun& run, const Target* leader, bool* holds,
                                 double gap_m) {
  constexpr double kDt = 0.1, kAccel = 2.0, kBrake = 3.0;
  const double c = std::cos(run.heading), s = std::sin(run.heading);
  const double min_gap = leader ? 0.5 * (leader->look.length + run.vehicle_length_m) + gap_m : 0;
  // Free road ahead up to here (the leader's rear minus the gap), or +inf.
  auto limit_at = [&](double t) {
    Pose lp;
    if (!leader || !leader->pose_at(t, &lp)) return 1e18;
    return (lp.x - run.x0) * c + (lp.y - run.y0) * s - min_gap;
  };
  std::vector<Keyframe> k;
  double t = run.enter_s;
  while (limit_at(t) < 0 && t < run.until_s) t += kDt;  // the lane start is still blocked
  double pos = 0, v = run.speed_m_s;
  bool stop_done = run.stop_at_m < 0;
  double stopped_until = -1;
  auto push = [&](double vel) {
    const Keyframe kf{t, run.x0 + pos * c, run.y0 + pos * s, run.heading, pos};
    // Merge runs of constant speed: only keep the keyframes where the speed changes.
    if (k.size() >= 2) {
      const Keyframe& a = k[k.size() - 2];
      const Keyframe& b = k.back();
      const double v_ab = (b.dist_m - a.dist_m) / std::max(b.t_s - a.t_s, 1e-9);
      if (std::fabs(v_ab - vel) < 1e-6) {
        k.back() = kf;
        return;
      }
    }
    k.push_back(kf);
  };
  k.push_back({t, run.x0, run.y0, run.heading, 0.0});
  *holds = false;
  while (pos < run.length_m) {
    if (t >= run.until_s) {
      *holds = true;
      break;
    }
    double v_des = run.speed_m_s;
    if (stopped_until >= 0) {
      if (t + 1e-9 >= stopped_until) {
        stopped_until = -1;
        stop_done = true;
      } else {
        v_des = 0;
      }
    } else if (!stop_done) {
      const double to_go = run.stop_at_m - pos;
      if (to_go <= 0.05) {
        if (std::isinf(run.stop_s)) {
          *holds = true;
          break;
        }
        stopped_until = t + run.stop_s;
        v = v_des = 0;
      } else {
        v_des = std::min(v_des, std::sqrt(2 * kBrake * to_go));
      }
    }
    v = v_des > v ? std::min(v_des, v + kAccel * kDt) : v_des;
    double next = pos + v * kDt;
    if (!stop_done && stopped_until < 0) next = std::min(next, run.stop_at_m);
    next = std::max(pos, std::min(next, limit_at(t + kDt)));
    const double vel = (next - pos) / kDt;
    v = vel;
    pos = next;
    t += kDt;
    push(vel);
  }
  return k;
}

}  // namespace lxg::sim
