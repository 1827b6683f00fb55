// hal/eth.h on zynq-qemu: GEM0 through the shared Cadence GEM driver when QEMU's command line
// (-append) holds "lidar=gem" (a capture replayed into -netdev: tests/e2e/; replayed.h), else
// the emulated crossing's synthetic lidar (crossing.cpp: the boot test, the qemu-node suite).
#include "boards/common/eth_gem.h"
#include "boards/zynq-qemu/crossing.h"
#include "boards/zynq-qemu/replayed.h"

using lxg::fw::lidar_is_gem;

namespace hal {

Status eth_init(const EthConfig& config) {
  return lidar_is_gem() ? lxg::fw::gem_eth_init(config) : synthetic_eth_init(config);
}
Status eth_receive(MutableByteSpan buf, std::size_t* len) {
  if (!lidar_is_gem()) return synthetic_eth_receive(buf, len);
  lxg::fw::replay_receive_call();
  const Status s = lxg::fw::gem_eth_receive(buf, len);
  if (s.is_ok()) lxg::fw::replay_frame_received();
  return s;
}
bool eth_link_up() { return lidar_is_gem() ? lxg::fw::gem_eth_link_up() : synthetic_eth_link_up(); }
EthStats eth_stats() { return lidar_is_gem() ? lxg::fw::gem_eth_stats() : synthetic_eth_stats(); }

}  // namespace hal
