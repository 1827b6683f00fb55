#include "tools/lib/sim/labels.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace lxg::sim {

Aabb CrMm::metres() const {
  Aabb b;
  b.lo = {x0 / 1000.0, y0 / 1000.0, z0 / 1000.0};
  b.hi = {x1 / 1000.0, y1 / 1000.0, z1 / 1000.0};
  return b;
}

LabelBook::LabelBook(const CrMm& cr, int min_points, const std::vector<Target>* targets,
                     const Mat3& sensor_from_scene, std::ostream* out)
    : cr_(cr), min_points_(min_points), rot_(sensor_from_scene), out_(out) {
  if (targets)
    for (const auto& t : *targets) by_id_[t.id] = &t;
}

void LabelBook::open(int w) {
  if (w == current_) return;
  flush();
  current_ = w;
  packets_ = 0;
  cr_points_ = 0;
  acc_.clear();
}

void LabelBook::touch(int w, std::uint32_t ts_us) {
  open(w);
  if (packets_ == 0) first_ts_ = ts_us;
  last_ts_ = ts_us;
  ++packets_;
}

void LabelBook::point(int w, std::int32_t owner, std::int32_t x_mm, std::int32_t y_mm,
                      std::int32_t z_mm, double t_s) {
  if (w != current_) return;  // touch() opens the window first
  ++cr_points_;
  if (owner <= 0) return;
  Acc& a = acc_[owner];
  const std::int32_t p[3] = {x_mm, y_mm, z_mm};
  for (int i = 0; i < 3; ++i) {
    a.lo[i] = a.points ? std::min(a.lo[i], p[i]) : p[i];
    a.hi[i] = a.points ? std::max(a.hi[i], p[i]) : p[i];
  }
  ++a.points;
  a.sum_t += t_s;
}

void LabelBook::geometry(int w, std::int32_t owner, const Aabb& box_m) {
  if (w != current_) return;
  acc_[owner].geom.add(box_m);
}

namespace {
void append_box(std::string* s, const std::int32_t lo[3], const std::int32_t hi[3]) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%d,%d,%d,%d,%d,%d]", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  *s += buf;
}
}  // namespace

void LabelBook::flush() {
  if (current_ < 0) return;
  std::string line;
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"frame\":%d,\"t_us\":%u,\"t_end_us\":%u,\"packets\":%d,\"cr_points\":%d,\"targets\":[",
                current_, first_ts_, last_ts_, packets_, cr_points_);
  line += buf;
  bool first = true;
  for (const auto& [id, a] : acc_) {
    if (a.points < min_points_) continue;
    const Target* t = by_id_.count(id) ? by_id_.at(id) : nullptr;
    const double t_mean = a.sum_t / a.points;
    std::int32_t lo[3], hi[3];
    if (!a.geom.empty()) {
      // Nearest mm: the geometry is exact, floor/ceil would turn 1e-13 into a millimetre.
      const double g[6] = {a.geom.lo.x, a.geom.lo.y, a.geom.lo.z, a.geom.hi.x, a.geom.hi.y, a.geom.hi.z};
      for (int i = 0; i < 3; ++i) {
        lo[i] = static_cast<std::int32_t>(std::lround(g[i] * 1000));
        hi[i] = static_cast<std::int32_t>(std::lround(g[i + 3] * 1000));
      }
      const std::int32_t cl[3] = {cr_.x0, cr_.y0, cr_.z0}, ch[3] = {cr_.x1, cr_.y1, cr_.z1};
      for (int i = 0; i < 3; ++i) {
        lo[i] = std::clamp(lo[i], cl[i], ch[i]);
        hi[i] = std::clamp(hi[i], cl[i], ch[i]);
      }
    } else {
      std::copy(a.lo, a.lo + 3, lo);
      std::copy(a.hi, a.hi + 3, hi);
    }
    Vec3 v{0, 0, 0};
    const char* cls = "unknown";
    if (t) {
      Pose p;
      if (t->pose_at(t_mean, &p)) v = rot_ * Vec3{p.vx, p.vy, 0.0};
      cls = class_name(t->class_at(t_mean));
    }
    std::snprintf(buf, sizeof buf, "%s{\"id\":%d,\"class\":\"%s\",\"bbox_mm\":", first ? "" : ",",
                  id, cls);
    line += buf;
    append_box(&line, lo, hi);
    line += ",\"hits_bbox_mm\":";
    append_box(&line, a.lo, a.hi);
    std::snprintf(buf, sizeof buf, ",\"points\":%d,\"velocity_mm_s\":[%ld,%ld,%ld]}", a.points,
                  std::lround(v.x * 1000), std::lround(v.y * 1000), std::lround(v.z * 1000));
    line += buf;
    first = false;
    ++labelled_;
  }
  line += "]}\n";
  if (out_) out_->write(line.data(), static_cast<std::streamsize>(line.size()));
  ++written_;
  current_ = -1;
}

void LabelBook::finish() { flush(); }

}  // namespace lxg::sim
