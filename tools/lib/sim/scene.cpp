#include "tools/lib/sim/scene.h"

#include <algorithm>

#include "tools/lib/sim/rng.h"

namespace lxg::sim {

namespace {
constexpr int kLatticeCells = 256;  // per side; the bumps repeat every 256 cells
float lattice_value(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  const auto key = static_cast<std::uint64_t>((i & (kLatticeCells - 1)) * kLatticeCells + (j & (kLatticeCells - 1)));
  return static_cast<float>(2.0 * hash_unit(seed, key) - 1.0);
}
double smooth(double f) { return f * f * (3.0 - 2.0 * f); }
}  // namespace

void Ground::prepare() {
  if (!lattice.empty()) return;
  lattice.resize(kLatticeCells * kLatticeCells);
  for (int i = 0; i < kLatticeCells; ++i)
    for (int j = 0; j < kLatticeCells; ++j) lattice[i * kLatticeCells + j] = lattice_value(seed, i, j);
}

double Ground::height_at(double x, double y) const {
  if (roughness_m <= 0) return z;
  const double gx = x / cell_m, gy = y / cell_m;
  const double fx0 = std::floor(gx), fy0 = std::floor(gy);
  const auto i = static_cast<std::int64_t>(fx0), j = static_cast<std::int64_t>(fy0);
  auto at = [&](std::int64_t a, std::int64_t b) -> double {
    if (lattice.empty()) return lattice_value(seed, a, b);
    return lattice[static_cast<std::size_t>((a & (kLatticeCells - 1)) * kLatticeCells + (b & (kLatticeCells - 1)))];
  };
  const double fx = smooth(gx - fx0), fy = smooth(gy - fy0);
  const double a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
  const double lo = a + (b - a) * fx, hi = c + (d - c) * fx;
  return z + roughness_m * (lo + (hi - lo) * fy);
}

const Material& Ground::material_at(double x, double y) const {
  for (auto it = regions.rbegin(); it != regions.rend(); ++it)
    if (x >= it->x0 && x <= it->x1 && y >= it->y0 && y <= it->y1) return it->mat;
  return base;
}

Vec3 Sway::offset(double t_s) const {
  const double w = (std::sin(2 * kPi * f1_hz * t_s + ph1) + 0.35 * std::sin(2 * kPi * f2_hz * t_s + ph2)) /
                   1.35;
  return {amp_m * w * std::cos(dir_rad), amp_m * w * std::sin(dir_rad), 0.0};
}

double Site::support_z(double x, double y) const {
  double h = 0;
  for (const auto& s : supports)
    if (x >= s.x0 && x <= s.x1 && y >= s.y0 && y <= s.y1) h = std::max(h, s.height_m);
  return ground.z + h;
}

Caster::Caster(const Site& site, const std::vector<std::pair<double, double>>& bands)
    : ground_(site.ground), prims_(site.prims), sway_(site.sway) {
  ground_.prepare();
  std::vector<std::pair<double, double>> band_list = bands;
  if (band_list.empty()) band_list.push_back({-kPi / 2, kPi / 2});
  bands_ = static_cast<int>(band_list.size());
  std::vector<double> grow(prims_.size(), 0.0);
  for (const auto& s : sway_)
    if (s.prim < grow.size()) grow[s.prim] = std::max(grow[s.prim], s.amp_m);
  // Entries: (list = bin x bands + band, prim, elevation interval of the prim's part inside
  // that bin's wedge).
  std::vector<std::pair<int, Entry>> all;
  for (std::size_t i = 0; i < prims_.size(); ++i) {
    const Aabb box = prims_[i].bounds().grown(grow[i] + 1e-6);
    const AngularBounds ab = angular_bounds(box);
    int b0 = 0, b1 = kBins - 1;
    if (!ab.all_az) {
      b0 = static_cast<int>(ab.az_lo / kBinDeg);
      b1 = std::min(static_cast<int>(ab.az_hi / kBinDeg), b0 + kBins - 1);
    }
    for (int b = b0; b <= b1; ++b) {
      const int bin = b % kBins;
      double lo = 0, hi = 0;
      if (!wedge_elevation(box, bin * kBinDeg, (bin + 1) * kBinDeg, &lo, &hi)) continue;
      const Entry e{static_cast<std::uint32_t>(i), static_cast<float>(lo - 1e-6), static_cast<float>(hi + 1e-6)};
      for (int k = 0; k < bands_; ++k)
        if (e.el_hi >= band_list[static_cast<std::size_t>(k)].first && e.el_lo <= band_list[static_cast<std::size_t>(k)].second)
          all.push_back({bin * bands_ + k, e});
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t lists = static_cast<std::size_t>(kBins) * static_cast<std::size_t>(bands_);
  bin_start_.assign(lists + 1, 0);
  for (const auto& [list, e] : all) ++bin_start_[static_cast<std::size_t>(list) + 1];
  for (std::size_t b = 0; b < lists; ++b) bin_start_[b + 1] += bin_start_[b];
  entries_.reserve(all.size());
  for (const auto& [list, e] : all) entries_.push_back(e);
}

void Caster::set_time(double t_s) {
  for (const auto& s : sway_) prims_[s.prim].c = s.base + s.offset(t_s);
}

void Caster::add_dynamic(const Prim& p) { dynamic_.push_back({p, angular_bounds(p.bounds())}); }

bool Caster::cast(const Ray& r, double az_deg, double el_rad, std::uint64_t ray_key, double t_max,
                  Hit* hit, int band) const {
  double best = t_max;
  bool found = false;
  if (ground_.enabled && r.d.z < -1e-9) {
    const double t0 = (ground_.z - r.o.z) / r.d.z;
    if (t0 < best + 1.0) {
      const Vec3 p = r.o + r.d * t0;
      const double t = (ground_.height_at(p.x, p.y) - r.o.z) / r.d.z;
      if (t > 0 && t < best) {
        best = t;
        found = true;
        hit->owner = kOwnerGround;
        hit->cos_inc = -r.d.z;
        hit->mat = ground_.material_at(p.x, p.y);
      }
    }
  }
  const int bin = std::clamp(static_cast<int>(az_deg / kBinDeg), 0, kBins - 1);
  const auto list = static_cast<std::size_t>(bin * bands_ + std::clamp(band, 0, bands_ - 1));
  const auto el = static_cast<float>(el_rad);
  double t = 0, c = 0;
  for (std::uint32_t k = bin_start_[list]; k < bin_start_[list + 1]; ++k) {
    const Entry& e = entries_[k];
    if (el < e.el_lo || el > e.el_hi) continue;
    const Prim& p = prims_[e.prim];
    if (!intersect(p, r, best, &t, &c)) continue;
    if (p.mat.pass_prob > 0 && hash_unit(ray_key, e.prim) < p.mat.pass_prob) continue;
    best = t;
    found = true;
    hit->owner = p.owner;
    hit->cos_inc = c;
    hit->mat = p.mat;
  }
  for (std::size_t j = 0; j < dynamic_.size(); ++j) {
    const Dynamic& d = dynamic_[j];
    if (!d.ab.contains(az_deg, el_rad)) continue;
    if (!intersect(d.prim, r, best, &t, &c)) continue;
    if (d.prim.mat.pass_prob > 0 && hash_unit(ray_key, 0x40000000u + j) < d.prim.mat.pass_prob)
      continue;
    best = t;
    found = true;
    hit->owner = d.prim.owner;
    hit->cos_inc = c;
    hit->mat = d.prim.mat;
  }
  if (found) hit->t = best;
  return found;
}

}  // namespace lxg::sim
