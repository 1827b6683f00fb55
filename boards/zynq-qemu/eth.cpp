// hal/eth.h on zynq-qemu: GEM0 through the shared Cadence GEM driver when QEMU's command line
// (-append) holds "eth-node" or "lidar=gem" (a capture replayed into -netdev: tests/e2e/), else
// the emulated crossing's synthetic lidar (crossing.cpp: the boot test, the qemu-node suite).
#include <cstring>

#include "boards/common/board.h"
#include "boards/common/eth_gem.h"
#include "boards/zynq-qemu/crossing.h"

namespace {

bool use_gem() {
  static const bool gem = std::strstr(lxg::fw::board_command_line(), "eth-node") != nullptr ||
                          std::strstr(lxg::fw::board_command_line(), "lidar=gem") != nullptr;
  return gem;
}

}  // namespace

namespace hal {

Status eth_init(const EthConfig& config) {
  return use_gem() ? lxg::fw::gem_eth_init(config) : synthetic_eth_init(config);
}
Status eth_receive(MutableByteSpan buf, std::size_t* len) {
  return use_gem() ? lxg::fw::gem_eth_receive(buf, len) : synthetic_eth_receive(buf, len);
}
bool eth_link_up() { return use_gem() ? lxg::fw::gem_eth_link_up() : synthetic_eth_link_up(); }
EthStats eth_stats() { return use_gem() ? lxg::fw::gem_eth_stats() : synthetic_eth_stats(); }

}  // namespace hal
