// hal/eth.h on the SAMA5D3: the GMAC through the shared Cadence GEM driver (eth_gem.cpp).
#include "boards/common/eth_gem.h"

namespace hal {

Status eth_init(const EthConfig& config) { return lxg::fw::gem_eth_init(config); }
Status eth_receive(MutableByteSpan buf, std::size_t* len) { return lxg::fw::gem_eth_receive(buf, len); }
bool eth_link_up() { return lxg::fw::gem_eth_link_up(); }
EthStats eth_stats() { return lxg::fw::gem_eth_stats(); }

}  // namespace hal
