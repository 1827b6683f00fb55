// clusters: compact targets in 3D that the XZ image chain does not see (learned mode, behind the
// range gate), handed to objects.h's small-object rule as boxes.
//
// Why: the paper's chain finds a target only where its returns pile up in the smoothed XZ
// image above the threshold. A target seen by a few returns spread over neighbouring lasers (a
// cyclist end-on at 12 m, a wheelchair at 11 m, a pedestrian's legs stepping into the CR) makes
// one 5-pixel cross per return, each alone in the image: under the threshold (the smoothed
// peak of one cross of colour 34 is 6), so no component, and nothing for the min area or the
// small-object rule to judge. In 3D those returns are neighbours: consecutive firings of one
// laser, or the lasers just above and below, at nearly the same range.
//
// So: the foreground points that lie deep in front of the static scene (RangeGate::deep, the
// small-object rule's evidence) are linked by the isolated filter's neighbour relation
// (isolated.h: within max_gap_cdeg of azimuth, adjacent lasers in elevation, the range
// tolerance), and each connected group is a cluster. A cluster of at least small_points points
// spanning at least small_size_mm in x, y or z, whose pixel box meets no component of the image
// chain, becomes a component of area 0 (appended after the image's): measure_objects then keeps
// it as a small object backed by its own points. What leaks through the gate from static
// clutter lies just in front of it (not deep), and rain or snow returns are alone in 3D.
//
// Input order: the points in firing order (Sweep's), so a point's neighbours are near it in the
// array (as drop_isolated relies on). At most kMaxClusterPoints deep points are clustered; a
// frame with more counts the rest in skipped() (the image chain sees such a crowd anyway).
// Memory: 144 KB of scratch at the firmware's capacities, 256 KB at the host's (ClusterFinderBuffers, which the Pipeline shares), static. Cost: O(deep points x window), a union-find over them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "lxguard/image/ccl.h"
#include "lxguard/image/component.h"
#include "lxguard/scene/isolated.h"
#include "lxguard/scene/objects.h"
#include "lxguard/base/point.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/image/raster_map.h"
#include "lxguard/base/span.h"

namespace lxg {

inline constexpr std::size_t kMaxClusterPoints = 8192;

// Both halves have their one home elsewhere: the small-object rule's fields of `rule` (points,
// span and depth; small_size_mm 0: no clusters) and the isolated filter's neighbour relation.
struct ClusterParams {
  ObjectParams rule;
  IsolatedParams link;  // its `enabled` is not asked
};

// The finder's scratch (144 KB / 256 KB at kMaxClusterPoints), used within find() only: apart from
// the finder so that the Pipeline can lend it from storage the calibration phases use while no
// calibration holds it (pipeline.h, PhaseBuffers). find() writes before it reads.
// Indices into the frame buffer and bounds in the points' own coordinate type, so the scratch is
// 18 B per point at the firmware's capacities (16-bit points, 30,720 frame points), 32 at the host's.
using ClusterPointIndex = std::conditional_t<(kMaxFramePoints <= 65536), std::uint16_t, std::uint32_t>;
struct ClusterFinderBuffers {
  ClusterPointIndex index[kMaxClusterPoints];  // into the points span (a longer span than kMaxFramePoints: its tail is skipped)
  std::uint16_t parent[kMaxClusterPoints];
  std::uint16_t count[kMaxClusterPoints];
  PointCoord x_min[kMaxClusterPoints], x_max[kMaxClusterPoints];
  PointCoord y_min[kMaxClusterPoints], y_max[kMaxClusterPoints];
  PointCoord z_min[kMaxClusterPoints], z_max[kMaxClusterPoints];
};

class ClusterFinder {
 public:
  // `buffers` is borrowed for the finder's life, used only during find().
  explicit ClusterFinder(ClusterFinderBuffers& buffers) : buffers_(buffers) {}
  ClusterFinder(const ClusterFinder&) = delete;
  ClusterFinder& operator=(const ClusterFinder&) = delete;

  // Finds the qualifying clusters of `points` (above), as pixel boxes of `map` in the order of
  // their first point (boxes(); more than kMaxComponents count in boxes().dropped()).
  void find(Span<const Point> points, const RangeGate& gate, const ClusterParams& params, const RasterMap& map);
  const ComponentList& boxes() const { return boxes_; }

  std::uint32_t clustered() const { return clustered_; }  // deep points of the last call
  std::uint32_t skipped() const { return skipped_; }      // deep points beyond kMaxClusterPoints

 private:
  std::uint16_t root(std::uint16_t i);  // union-find

  ClusterFinderBuffers& buffers_;
  ClusterPointIndex (&index_)[kMaxClusterPoints] = buffers_.index;
  std::uint16_t (&parent_)[kMaxClusterPoints] = buffers_.parent;
  std::uint16_t (&count_)[kMaxClusterPoints] = buffers_.count;
  PointCoord (&x_min_)[kMaxClusterPoints] = buffers_.x_min;
  PointCoord (&x_max_)[kMaxClusterPoints] = buffers_.x_max;
  PointCoord (&y_min_)[kMaxClusterPoints] = buffers_.y_min;
  PointCoord (&y_max_)[kMaxClusterPoints] = buffers_.y_max;
  PointCoord (&z_min_)[kMaxClusterPoints] = buffers_.z_min;
  PointCoord (&z_max_)[kMaxClusterPoints] = buffers_.z_max;
  ComponentList boxes_;
  std::uint32_t clustered_ = 0;
  std::uint32_t skipped_ = 0;
};

// A finder with buffers of its own (tools and tests).
struct ClusterFinderStorage {
  ClusterFinderBuffers finder_buffers;
};
class OwnedClusterFinder : private ClusterFinderStorage, public ClusterFinder {
 public:
  OwnedClusterFinder() : ClusterFinder(finder_buffers) {}
};

// The pixel box of an mm box [x0, x1] x [z0, z1] (clamped to the map: every CR point lies in it),
// with pixels and area 0 (under any min area). segments.h boxes its segments the same way.
Component pixel_box_of(const RasterMap& map, std::int32_t x0, std::int32_t x1, std::int32_t z0, std::int32_t z1);
// Whether two pixel boxes share a pixel.
bool boxes_meet(const Component& a, const Component& b);

// Appends to *components (the image chain's) the cluster boxes that meet none of them; returns
// how many. Cluster boxes that meet each other are appended as one box, their union (objects are
// measured from the points inside their box: two such boxes would report one target twice with
// the same measurement). A full list counts the rest in components->dropped(), as do the
// clusters that boxes() could not hold.
std::size_t append_clusters(const ComponentList& clusters, ComponentList* components);

}  // namespace lxg
