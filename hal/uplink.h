// Uplink to the train: the node's wireless link that carries authenticated alert and
// heartbeat messages (lxg message module) as datagrams.
//
// The message is opaque here: the HAL neither parses nor authenticates it, it only moves
// bytes. Sending copies the message into the driver's transmit queue, so the caller may reuse
// its buffer as soon as uplink_send returns.
//
// The link is two-way: datagrams from the train side (the session layer's handshakes) queue up
// for uplink_receive. It never blocks: uplink_poll does the link's work in small steps (the
// ESP-AT boards: reading the module's UART, answering it, timeouts and re-joins), and every call
// here returns at once whatever the link is doing.
//
// Threading: not ISR-safe; call from the main loop only.
#pragma once

#include "hal/types.h"
#include "lxguard/link/link_status.h"

namespace hal {

// Largest message the uplink carries in one datagram: a UDP payload inside a 1500-byte MTU
// (1500 - 20 IPv4 - 8 UDP). An encoder must fit the alert into this, not rely on fragmentation.
inline constexpr std::size_t kMaxUplinkBytes = 1472;

// Where the uplink goes, from the site bundle. Strings NUL-terminated.
struct UplinkSettings {
  char ssid[33] = {};        // the access point (1..32 bytes)
  char passphrase[65] = {};  // WPA2 passphrase (8..63) or 64 hex digits; empty: an open network
  std::uint32_t train_ip = 0;        // the train side's IPv4 address, host order
  std::uint16_t train_port = 47800;  // its UDP port (lxguard listen --udp)
  std::uint16_t local_port = 47801;  // the node's UDP port, where the train side's datagrams arrive
};

// Starts the link (module reset, then probe, join and open in later uplink_poll calls).
// Calling it again restarts the link. Returns:
//   kOk                 started; uplink_ready() turns true once joined and open
//   kInvalidArgument    a setting is unusable (empty SSID, address or port 0); the reason names it
Status uplink_init(const UplinkSettings& settings);

// Advances the link: call once per main-loop iteration (and more often when idle). Bounded work
// per call, never waits for the module. Before uplink_init it does nothing.
void uplink_poll();

// Queues one message for transmission. `message` is borrowed for the call only.
// Returns:
//   kOk                 queued (not yet acknowledged: the train side detects loss by sequence
//                       numbers and heartbeat timeouts)
//   kInvalidArgument    message is empty or longer than kMaxUplinkBytes; nothing queued
//   kUnavailable        the link is down (not associated / no route to the train); nothing queued
//   kResourceExhausted  the transmit queue is full; nothing queued (try again next frame)
Status uplink_send(ByteSpan message);

// True when uplink_send can currently deliver (associated, and the UDP connection open).
bool uplink_ready();

// Copies the oldest datagram received from the train side into `buf`; *len = its length.
// `buf` is borrowed for the call only. Returns:
//   kOk                 one datagram copied (1..kMaxUplinkBytes bytes)
//   kUnavailable        none waiting; *len = 0
//   kResourceExhausted  longer than buf.size(): dropped; *len = its true length
//   kInvalidArgument    len is null
// Datagrams arriving while the receive queue is full are dropped and counted (rx_dropped).
Status uplink_receive(MutableByteSpan buf, std::size_t* len);

// The link's state, the reason of its last failure and its counters: what the node reports in
// every heartbeat. All zero / kOff before uplink_init.
lxg::LinkStatus uplink_status();

}  // namespace hal
