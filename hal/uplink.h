// Uplink to the train: the node's wireless link that carries authenticated alert and
// heartbeat messages (lxg message module) as datagrams.
//
// The message is opaque here: the HAL neither parses nor authenticates it, it only moves
// bytes. Sending copies the message into the driver's transmit queue, so the caller may reuse
// its buffer as soon as uplink_send returns.
//
// Threading: not ISR-safe; call from the main loop only.
#pragma once

#include "hal/types.h"

namespace hal {

// Largest message the uplink carries in one datagram: a UDP payload inside a 1500-byte MTU
// (1500 - 20 IPv4 - 8 UDP). An encoder must fit the alert into this, not rely on fragmentation.
inline constexpr std::size_t kMaxUplinkBytes = 1472;

// Queues one message for transmission. `message` is borrowed for the call only.
// Returns:
//   kOk                 queued (not yet acknowledged: the train side detects loss by sequence
//                       numbers and heartbeat timeouts)
//   kInvalidArgument    message is empty or longer than kMaxUplinkBytes; nothing queued
//   kUnavailable        the link is down (not associated / no route to the train); nothing queued
//   kResourceExhausted  the transmit queue is full; nothing queued (try again next frame)
Status uplink_send(ByteSpan message);

// True when uplink_send can currently deliver (the link is associated).
bool uplink_ready();

}  // namespace hal
