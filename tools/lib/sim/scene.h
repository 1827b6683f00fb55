// The fixed world the sensor looks at (Site: ground, surroundings, swaying vegetation) and the
// ray caster over it plus the moving targets of the moment.
//
// Speed: every ray starts at the origin, so the caster bins the fixed primitives by the azimuth
// interval they cover as seen from there (0.5 deg bins) and, within a bin, by elevation band:
// a VLP-16 fires at 16 elevations only (a little more spread when mis-aimed), so each band's
// list holds just the primitives whose part inside the bin's wedge reaches that band, and a ray
// tests one short list. Moving primitives are posed once per packet by the simulator and handed
// in with add_dynamic(); they are culled by their own azimuth/elevation bounds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/lib/sim/geometry.h"

namespace lxg::sim {

struct GroundRegion {
  std::string name;  // "road", "stop line", ...
  double x0, x1, y0, y1;
  Material mat;
};

// A horizontal ground plane with a little roughness (value noise on a grid) and a material
// that depends on where it is hit (later regions win over earlier ones).
struct Ground {
  bool enabled = true;
  double z = -1.85;           // m, scene frame: the sensor stands this high above the road
  double roughness_m = 0.008; // peak height of the bumps
  double cell_m = 0.5;
  std::uint64_t seed = 0;
  Material base{18, 0, 0};    // gravel and grass
  std::vector<GroundRegion> regions;
  std::vector<float> lattice;  // filled by prepare()

  // Tabulates the bump lattice (256 x 256 cells, repeating every 128 m); height_at() gives
  // the same values with or without it, only faster with it.
  void prepare();
  double height_at(double x, double y) const;  // z of the surface at (x, y)
  const Material& material_at(double x, double y) const;
};

// A fixed primitive that moves a little (vegetation in the wind): smooth and deterministic.
struct Sway {
  std::size_t prim = 0;
  Vec3 base;
  double amp_m = 0.03;
  double dir_rad = 0;  // horizontal direction of the motion
  double f1_hz = 0.3, f2_hz = 0.9, ph1 = 0, ph2 = 0;
  Vec3 offset(double t_s) const;
};

// Where targets stand: the top of a raised surface (sidewalk slab, ballast, sleepers).
struct Support {
  double x0, x1, y0, y1;
  double height_m;  // above the ground plane
};

struct Site {
  std::string name;
  std::vector<Prim> prims;
  std::vector<Sway> sway;
  std::vector<Support> supports;
  Ground ground;

  // z a target at (x, y) stands on: the ground plus the highest support there.
  double support_z(double x, double y) const;
};

// The level crossing of the scenarios (site.cpp): road, sidewalks, track, hut, barriers,
// signals, lamps, walls, buildings, vegetation. `wet` darkens the ground (night-rain), `snow`
// covers it (bright).
enum class GroundCover : std::uint8_t { kDry, kWet, kSnow };
Site make_level_crossing(std::uint64_t seed, GroundCover cover);

struct Hit {
  double t = 0;        // range, m
  double cos_inc = 1;  // cosine between the ray and the surface normal
  std::int32_t owner = kOwnerStatic;
  Material mat;
};

class Caster {
 public:
  // bands: the elevation intervals (radians) the rays will come in; a ray names its band.
  // Without bands, one band holds every elevation.
  explicit Caster(const Site& site, const std::vector<std::pair<double, double>>& bands = {});

  // Moves the swaying primitives to time t (seconds).
  void set_time(double t_s);
  void clear_dynamic() { dynamic_.clear(); }
  void add_dynamic(const Prim& p);

  // Closest hit of a ray from the origin within t_max. az_deg/el_rad are the ray's azimuth and
  // elevation in the scene frame (the caller has them); ray_key identifies the firing for the
  // pass-through draws, so that the result does not depend on the order of the search.
  bool cast(const Ray& r, double az_deg, double el_rad, std::uint64_t ray_key, double t_max,
            Hit* hit, int band = 0) const;

  std::size_t static_count() const { return prims_.size(); }

 private:
  struct Entry {
    std::uint32_t prim;
    float el_lo, el_hi;
  };
  struct Dynamic {
    Prim prim;
    AngularBounds ab;
  };
  static constexpr int kBins = 720;
  static constexpr double kBinDeg = 360.0 / kBins;

  Ground ground_;
  std::vector<Prim> prims_;
  std::vector<Sway> sway_;
  int bands_ = 1;
  std::vector<std::uint32_t> bin_start_;  // kBins * bands_ + 1 offsets into entries_
  std::vector<Entry> entries_;
  std::vector<Dynamic> dynamic_;
};

}  // namespace lxg::sim
