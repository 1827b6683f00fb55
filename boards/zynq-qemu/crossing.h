// The emulated crossing's synthetic lidar (crossing.cpp) behind the hal/eth.h contract, for
// eth.cpp to pick when the command line does not ask for the GEM.
#pragma once

#include <cstddef>

#include "hal/eth.h"

namespace hal {

Status synthetic_eth_init(const EthConfig& config);
Status synthetic_eth_receive(MutableByteSpan buf, std::size_t* len);
bool synthetic_eth_link_up();
EthStats synthetic_eth_stats();

}  // namespace hal
