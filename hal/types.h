// Shared vocabulary of the hardware interfaces (hal/*.h).
//
// The HAL is a set of free functions in namespace hal, one implementation per board linked
// in at build time (boards/<board>/board.mk lists them; hal/host/ is the simulated one).
// A function a board does not implement is a link error, which is the point: nothing is
// silently stubbed. Errors are the core's lxg::Status, so a HAL failure carries its reason
// into the same counters and logs as a malformed packet.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace hal {

using lxg::ByteSpan;
using lxg::MutableByteSpan;
using lxg::Status;
using lxg::StatusCode;

}  // namespace hal
