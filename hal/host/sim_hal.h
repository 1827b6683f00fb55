// The simulated HAL of the host build: the hal/*.h functions backed by queues and a simulated
// clock, plus the injection and inspection API below that tests and host tools drive it with.
//
// Time is simulated and deterministic: it moves only through advance_us(), clock_delay_us()
// and standby, never with the wall clock, so a test of "no data for 500 ms" is exact and fast.
// The simulation mimics the hardware where the difference matters to callers: a bounded
// receive ring that overruns, the MAC's address filter and minimum frame size, a write-once
// watchdog that expires when not fed (and pauses in standby, like the SAMA5D3 WDT), standby
// that refuses to sleep with the lidar on.
//
// Two clocks: world time (sim::world_us(): what scheduled inputs, sent messages and the
// receiver in a test go by) and the node's clock (hal::clock_now_us(): microseconds since the
// node booted). They are the same until the first sim::reboot(), which restarts the node's.
//
// What survives sim::reboot() is what survives a reset on the boards: the boot epoch store
// (hal/epoch.h), the card (the image and the bundle slot, hal/image.h), and the world outside
// the node (the train-approach input and its schedule, the messages already sent, the console
// capture). reset() is a new node on a fresh card: nothing survives it.
//
// Host only (std containers, not thread-safe: one simulated node per process). Call reset()
// at the start of every test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/types.h"
#include "hal/uplink.h"

namespace hal::sim {

// Frames the simulated receive ring holds before it overruns (the GEM drivers use a ring of
// this many descriptors too; see lxg::kMaxFrameBytes for the frame size).
inline constexpr std::size_t kRxRingFrames = 64;
// The shortest frame on the wire without FCS; shorter injected frames are zero-padded to it.
inline constexpr std::size_t kMinFrameBytes = 60;
// Frames shorter than an Ethernet header cannot be addressed and are dropped as runts.
inline constexpr std::size_t kEthHeaderBytes = 14;

// Back to power-on: no frames, time 0, eth not initialised, link up, lidar off, train input
// low, no scheduled events, uplink up and empty, console empty, watchdog stopped, no epoch
// stored, an empty image and bundle slot.
void reset();

// A reset of the node (the watchdog's, or a power cycle with the backup supply held): the
// node's clock restarts at 0, eth, lidar, watchdog and the epoch of this boot go back to
// power-on; the epoch store, the card and the world go on (see above).
void reboot();
std::uint32_t reboot_count();
std::uint64_t world_us();  // world time: advances with the node's clock, never restarts

// --- Ethernet -------------------------------------------------------------------------------
enum class InjectResult : std::uint8_t {
  kQueued,      // in the ring; eth_receive will return it
  kFiltered,    // not addressed to the node (unicast to another MAC, or multicast) and not
                // promiscuous: dropped silently, as the MAC's filter does
  kRingFull,    // ring full: dropped, counted in EthStats::rx_overrun
  kOversize,    // longer than lxg::kMaxFrameBytes: dropped, counted in rx_oversize
  kRunt,        // shorter than 14 bytes: dropped, counted in rx_runt
  kNotStarted,  // eth_init has not succeeded: the MAC is off, nothing is received or counted
};
// Delivers one frame (destination MAC first, no FCS) as if it had arrived on the wire.
InjectResult inject_frame(ByteSpan frame);
std::size_t eth_pending();  // frames waiting in the ring
void set_eth_link(bool up);

// --- Clock and the train-approach input -----------------------------------------------------
// Moves simulated time forward, applying scheduled input changes on the way and expiring the
// watchdog if it is not fed in time.
void advance_us(std::uint64_t us);
// Sets the train-approach input now.
void set_train_approach(bool asserted);
// Changes the input at simulated time at_us (in the future, or now if at_us has passed);
// standby wakes at the first rising edge. Events are applied in time order.
void schedule_train_approach(std::uint64_t at_us, bool asserted);

// --- Power ----------------------------------------------------------------------------------
std::uint32_t lidar_switch_count();  // power_lidar calls that changed the state
std::uint64_t lidar_on_since_us();   // world time of the last switch-on (while on)
std::uint32_t standby_count();       // standby entries that actually slept
std::uint64_t standby_total_us();    // simulated time spent asleep

// --- Uplink ---------------------------------------------------------------------------------
struct SentMessage {
  std::uint64_t t_us = 0;  // world time of uplink_send
  std::vector<std::uint8_t> bytes;
};
const std::vector<SentMessage>& uplink_sent();
void clear_uplink_sent();
void set_uplink_up(bool up);
// Messages uplink_send accepts before reporting kResourceExhausted (a driver's full TX
// queue); clear_uplink_sent() empties the queue again. Default: unlimited.
void set_uplink_queue_limit(std::size_t messages);
// Datagrams from the train side: queued for uplink_receive (up to kUplinkRxQueue, like the
// ESP-AT driver's queue); false (and counted in rx_dropped) when full, empty or too long.
inline constexpr std::size_t kUplinkRxQueue = 4;
bool inject_uplink_datagram(ByteSpan datagram);
// The settings of the last successful uplink_init, or nullptr before it.
const hal::UplinkSettings* uplink_settings();
std::uint32_t uplink_poll_count();  // uplink_poll calls since reset()

// --- Console --------------------------------------------------------------------------------
const std::string& console_output();  // everything console_write has written, as written
void clear_console();

// --- Watchdog -------------------------------------------------------------------------------
bool watchdog_running();
// True once the watchdog expired (it latches, like the reset it stands for).
bool watchdog_expired();
std::uint32_t watchdog_feed_count();

// --- Boot epoch store (hal/epoch.h) -----------------------------------------------------------
// The stored epoch, as the board's store would hold it; `valid` false: nothing (or garbage)
// stored, as after the backup supply went flat.
void set_epoch_store(std::uint32_t epoch, bool valid = true);
std::uint32_t epoch_store();
bool epoch_store_valid();
void set_epoch_store_fails(bool fails);  // writes do not read back (a failing store)

// --- The card (hal/image.h) -------------------------------------------------------------------
void set_image(ByteSpan image_bound_part);  // what hal::image_bound_part() returns
void set_bundle(ByteSpan slot_bytes);       // what hal::bundle_slot() returns (copied)

}  // namespace hal::sim
