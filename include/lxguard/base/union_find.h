// The root of element i in a union-find forest stored as parent indices (parent[r] == r at a
// root), with path compression: the clusters (clusters.h) and the 3D segments (segments.h) both
// link neighbouring points this way, in time near linear in the points.
#pragma once

#include <cstdint>

namespace lxg {

inline std::uint16_t union_find_root(std::uint16_t* parent, std::uint16_t i) {
  std::uint16_t r = i;
  while (parent[r] != r) r = parent[r];
  while (parent[i] != r) {  // path compression
    const std::uint16_t next = parent[i];
    parent[i] = r;
    i = next;
  }
  return r;
}

}  // namespace lxg
