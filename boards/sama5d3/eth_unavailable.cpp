// hal/eth.h on the SAMA5D3 until the GMAC driver lands (issue 14, branch `gem`): the port is
// honestly absent. eth_init reports kUnavailable, which the node application turns into a
// reported FAULT (lidar_link) from boot; it never monitors without lidar data.
//
// STAND-IN: weak definitions, replaced with no edit here when the Cadence GEM driver links its
// own hal::eth_* (delete this file then).
#include "hal/eth.h"

namespace hal {

__attribute__((weak)) Status eth_init(const EthConfig&) {
  return Status(StatusCode::kUnavailable, "eth: no GMAC driver on this board yet (issue 14)");
}

__attribute__((weak)) Status eth_receive(MutableByteSpan, std::size_t* len) {
  if (len == nullptr) return Status(StatusCode::kInvalidArgument, "eth: len is null");
  *len = 0;
  return Status(StatusCode::kFailedPrecondition, "eth: not initialised");
}

__attribute__((weak)) bool eth_link_up() { return false; }

__attribute__((weak)) EthStats eth_stats() { return EthStats{}; }

}  // namespace hal
