// The GEM receive path (eth_gem.cpp) as each board's hal/eth.h implementation uses it: the same
// contract as hal::eth_init / eth_receive / eth_link_up / eth_stats (hal/eth.h).
#pragma once

#include <cstddef>

#include "hal/eth.h"

namespace lxg::fw {

hal::Status gem_eth_init(const hal::EthConfig& config);
hal::Status gem_eth_receive(hal::MutableByteSpan buf, std::size_t* len);
bool gem_eth_link_up();
hal::EthStats gem_eth_stats();

}  // namespace lxg::fw
