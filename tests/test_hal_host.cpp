// The simulated host HAL: each hal/*.h contract, driven through hal/host/sim_hal.h.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "hal/clock.h"
#include "hal/console.h"
#include "hal/epoch.h"
#include "hal/eth.h"
#include "hal/image.h"
#include "hal/host/sim_hal.h"
#include "hal/power.h"
#include "hal/uplink.h"
#include "hal/watchdog.h"
#include "lxguard/base/limits.h"

using lxg::StatusCode;

namespace {

constexpr std::uint8_t kNodeMac[6] = {0x02, 0x11, 0x22, 0x33, 0x44, 0x55};

// A frame of `size` bytes to `dst`, its payload bytes numbered from `seed` so frames differ.
std::vector<std::uint8_t> frame_to(const std::uint8_t* dst, std::size_t size, std::uint8_t seed = 0) {
  std::vector<std::uint8_t> f(size);
  for (std::size_t i = 0; i < size; ++i) f[i] = static_cast<std::uint8_t>(seed + i);
  for (std::size_t i = 0; i < 6 && i < size; ++i) f[i] = dst[i];
  return f;
}
constexpr std::uint8_t kBroadcast[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};

hal::sim::InjectResult inject(const std::vector<std::uint8_t>& f) {
  return hal::sim::inject_frame(lxg::ByteSpan(f.data(), f.size()));
}

void start_eth(bool promiscuous = false) {
  hal::EthConfig cfg;
  std::copy(kNodeMac, kNodeMac + 6, cfg.mac);
  cfg.promiscuous = promiscuous;
  REQUIRE(hal::eth_init(cfg).is_ok());
}

}  // namespace

TEST_CASE("sim eth: init validates the MAC and refuses a second init") {
  hal::sim::reset();
  std::array<std::uint8_t, 64> buf{};
  std::size_t len = 99;
  CHECK(hal::eth_receive(lxg::MutableByteSpan(buf.data(), buf.size()), &len).code() == StatusCode::kFailedPrecondition);
  CHECK(len == 0);
  CHECK(inject(frame_to(kBroadcast, 100)) == hal::sim::InjectResult::kNotStarted);

  hal::EthConfig multicast;
  multicast.mac[0] = 0x01;
  CHECK(hal::eth_init(multicast).code() == StatusCode::kInvalidArgument);
  hal::EthConfig zero;
  std::fill(zero.mac, zero.mac + 6, std::uint8_t{0});
  CHECK(hal::eth_init(zero).code() == StatusCode::kInvalidArgument);

  start_eth();
  CHECK(hal::eth_init(hal::EthConfig{}).code() == StatusCode::kFailedPrecondition);
  CHECK(hal::eth_receive(lxg::MutableByteSpan(buf.data(), buf.size()), nullptr).code() == StatusCode::kInvalidArgument);
}

TEST_CASE("sim eth: frames come out in order, byte for byte, short ones padded to 60") {
  hal::sim::reset();
  start_eth();
  const auto a = frame_to(kNodeMac, 1248, 7);  // a VLP-16 data frame's size
  const auto b = frame_to(kBroadcast, 42, 3);  // an ARP-sized frame
  const auto c = frame_to(kNodeMac, hal::sim::kEthHeaderBytes, 9);
  REQUIRE(inject(a) == hal::sim::InjectResult::kQueued);
  REQUIRE(inject(b) == hal::sim::InjectResult::kQueued);
  REQUIRE(inject(c) == hal::sim::InjectResult::kQueued);
  CHECK(hal::sim::eth_pending() == 3);

  std::array<std::uint8_t, lxg::kMaxFrameBytes> buf{};
  const lxg::MutableByteSpan span(buf.data(), buf.size());
  std::size_t len = 0;
  REQUIRE(hal::eth_receive(span, &len).is_ok());
  REQUIRE(len == a.size());
  CHECK(std::equal(a.begin(), a.end(), buf.begin()));

  buf.fill(0xAA);
  REQUIRE(hal::eth_receive(span, &len).is_ok());
  REQUIRE(len == hal::sim::kMinFrameBytes);
  CHECK(std::equal(b.begin(), b.end(), buf.begin()));
  for (std::size_t i = b.size(); i < len; ++i) CHECK(buf[i] == 0);

  REQUIRE(hal::eth_receive(span, &len).is_ok());
  CHECK(len == hal::sim::kMinFrameBytes);
  CHECK(std::equal(c.begin(), c.end(), buf.begin()));

  const lxg::Status empty = hal::eth_receive(span, &len);
  CHECK(empty.code() == StatusCode::kUnavailable);
  CHECK(len == 0);
  CHECK(hal::eth_stats().rx_frames == 3);
}

TEST_CASE("sim eth: runts and oversize frames are dropped and counted at the exact limits") {
  hal::sim::reset();
  start_eth();
  CHECK(inject(frame_to(kNodeMac, hal::sim::kEthHeaderBytes - 1)) == hal::sim::InjectResult::kRunt);
  CHECK(inject(frame_to(kNodeMac, 0)) == hal::sim::InjectResult::kRunt);
  CHECK(inject(frame_to(kNodeMac, lxg::kMaxFrameBytes)) == hal::sim::InjectResult::kQueued);
  CHECK(inject(frame_to(kNodeMac, lxg::kMaxFrameBytes + 1)) == hal::sim::InjectResult::kOversize);
  const hal::EthStats st = hal::eth_stats();
  CHECK(st.rx_runt == 2);
  CHECK(st.rx_oversize == 1);
  CHECK(hal::sim::eth_pending() == 1);
}

TEST_CASE("sim eth: a full ring overruns, counts the loss and keeps the oldest frames") {
  hal::sim::reset();
  start_eth();
  for (std::size_t i = 0; i < hal::sim::kRxRingFrames; ++i)
    REQUIRE(inject(frame_to(kNodeMac, 100, static_cast<std::uint8_t>(i))) == hal::sim::InjectResult::kQueued);
  CHECK(inject(frame_to(kNodeMac, 100, 200)) == hal::sim::InjectResult::kRingFull);
  CHECK(inject(frame_to(kNodeMac, 100, 201)) == hal::sim::InjectResult::kRingFull);
  CHECK(hal::eth_stats().rx_overrun == 2);

  std::array<std::uint8_t, 128> buf{};
  std::size_t len = 0;
  for (std::size_t i = 0; i < hal::sim::kRxRingFrames; ++i) {
    REQUIRE(hal::eth_receive(lxg::MutableByteSpan(buf.data(), buf.size()), &len).is_ok());
    CHECK(buf[6] == static_cast<std::uint8_t>(i + 6));  // payload numbered from the frame's seed
  }
  CHECK(hal::eth_receive(lxg::MutableByteSpan(buf.data(), buf.size()), &len).code() == StatusCode::kUnavailable);
  // Space again: the ring accepts frames once drained.
  CHECK(inject(frame_to(kNodeMac, 100)) == hal::sim::InjectResult::kQueued);
}

TEST_CASE("sim eth: a frame longer than the buffer is dropped with its true length") {
  hal::sim::reset();
  start_eth();
  REQUIRE(inject(frame_to(kNodeMac, 1248, 1)) == hal::sim::InjectResult::kQueued);
  REQUIRE(inject(frame_to(kNodeMac, 100, 2)) == hal::sim::InjectResult::kQueued);
  std::array<std::uint8_t, 1247> small{};
  std::size_t len = 0;
  const lxg::Status s = hal::eth_receive(lxg::MutableByteSpan(small.data(), small.size()), &len);
  CHECK(s.code() == StatusCode::kResourceExhausted);
  CHECK(len == 1248);
  CHECK(hal::eth_stats().rx_truncated == 1);
  // The next call returns the next frame: the long one is gone, not stuck at the head.
  REQUIRE(hal::eth_receive(lxg::MutableByteSpan(small.data(), small.size()), &len).is_ok());
  CHECK(len == 100);
  CHECK(small[6] == 8);
  CHECK(hal::eth_stats().rx_frames == 1);
}

TEST_CASE("sim eth: the address filter passes own unicast and broadcast only, unless promiscuous") {
  const std::uint8_t other[6] = {0x02, 0x11, 0x22, 0x33, 0x44, 0x56};
  const std::uint8_t multicast[6] = {0x01, 0x00, 0x5E, 0x00, 0x00, 0x01};
  hal::sim::reset();
  start_eth();
  CHECK(inject(frame_to(kNodeMac, 100)) == hal::sim::InjectResult::kQueued);
  CHECK(inject(frame_to(kBroadcast, 100)) == hal::sim::InjectResult::kQueued);
  CHECK(inject(frame_to(other, 100)) == hal::sim::InjectResult::kFiltered);
  CHECK(inject(frame_to(multicast, 100)) == hal::sim::InjectResult::kFiltered);
  CHECK(hal::sim::eth_pending() == 2);
  const hal::EthStats st = hal::eth_stats();
  CHECK(st.rx_overrun + st.rx_oversize + st.rx_runt + st.rx_truncated == 0);

  hal::sim::reset();
  start_eth(/*promiscuous=*/true);
  CHECK(inject(frame_to(other, 100)) == hal::sim::InjectResult::kQueued);
  CHECK(inject(frame_to(multicast, 100)) == hal::sim::InjectResult::kQueued);
}

TEST_CASE("sim eth: link state is reported, queued frames survive a link drop") {
  hal::sim::reset();
  start_eth();
  CHECK(hal::eth_link_up());
  REQUIRE(inject(frame_to(kNodeMac, 100)) == hal::sim::InjectResult::kQueued);
  hal::sim::set_eth_link(false);
  CHECK_FALSE(hal::eth_link_up());
  std::array<std::uint8_t, 128> buf{};
  std::size_t len = 0;
  CHECK(hal::eth_receive(lxg::MutableByteSpan(buf.data(), buf.size()), &len).is_ok());
}

TEST_CASE("sim clock: starts at zero and moves only when told") {
  hal::sim::reset();
  CHECK(hal::clock_now_us() == 0);
  CHECK(hal::clock_now_us() == 0);
  hal::sim::advance_us(1500);
  CHECK(hal::clock_now_us() == 1500);
  hal::clock_delay_us(250);
  CHECK(hal::clock_now_us() == 1750);
  hal::sim::advance_us(std::uint64_t{5} << 40);  // 64 bits: days of uptime do not wrap
  CHECK(hal::clock_now_us() == (std::uint64_t{5} << 40) + 1750);
}

TEST_CASE("sim uplink: captures messages with their time, enforces size and link") {
  hal::sim::reset();
  CHECK(hal::uplink_ready());
  std::vector<std::uint8_t> msg(hal::kMaxUplinkBytes);
  for (std::size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<std::uint8_t>(i * 7);
  hal::sim::advance_us(42);
  REQUIRE(hal::uplink_send(lxg::ByteSpan(msg.data(), msg.size())).is_ok());
  msg[0] ^= 0xFF;  // the HAL copied the message: the caller may reuse its buffer at once
  const std::vector<std::uint8_t> too_long(hal::kMaxUplinkBytes + 1, 1);
  CHECK(hal::uplink_send(lxg::ByteSpan(too_long.data(), too_long.size())).code() == StatusCode::kInvalidArgument);
  CHECK(hal::uplink_send(lxg::ByteSpan()).code() == StatusCode::kInvalidArgument);

  const auto& sent = hal::sim::uplink_sent();
  REQUIRE(sent.size() == 1);
  CHECK(sent[0].t_us == 42);
  REQUIRE(sent[0].bytes.size() == hal::kMaxUplinkBytes);
  CHECK(sent[0].bytes[0] == 0);
  CHECK(sent[0].bytes[100] == static_cast<std::uint8_t>(700));

  hal::sim::set_uplink_up(false);
  CHECK_FALSE(hal::uplink_ready());
  const std::uint8_t one[1] = {9};
  CHECK(hal::uplink_send(lxg::ByteSpan(one)).code() == StatusCode::kUnavailable);
  CHECK(hal::sim::uplink_sent().size() == 1);

  hal::sim::set_uplink_up(true);
  hal::sim::set_uplink_queue_limit(2);
  CHECK(hal::uplink_send(lxg::ByteSpan(one)).is_ok());
  CHECK(hal::uplink_send(lxg::ByteSpan(one)).code() == StatusCode::kResourceExhausted);
  hal::sim::clear_uplink_sent();
  CHECK(hal::uplink_send(lxg::ByteSpan(one)).is_ok());
}

TEST_CASE("sim uplink: settings checked, datagrams from the train side queued, status counted") {
  hal::sim::reset();
  CHECK(hal::uplink_status().state == lxg::LinkState::kOff);
  CHECK(hal::sim::uplink_settings() == nullptr);
  hal::UplinkSettings u;
  CHECK(hal::uplink_init(u).code() == StatusCode::kInvalidArgument);  // empty SSID
  std::strcpy(u.ssid, "crossing-7");
  CHECK(std::string(hal::uplink_init(u).reason()).find("train_ip") != std::string::npos);
  u.train_ip = 0x7F000001u;
  REQUIRE(hal::uplink_init(u).is_ok());
  REQUIRE(hal::sim::uplink_settings() != nullptr);
  CHECK(std::string(hal::sim::uplink_settings()->ssid) == "crossing-7");
  hal::uplink_poll();
  CHECK(hal::sim::uplink_poll_count() == 1);
  CHECK(hal::uplink_status().state == lxg::LinkState::kReady);

  std::uint8_t buf[8];
  std::size_t len = 5;
  CHECK(hal::uplink_receive(lxg::MutableByteSpan(buf), &len).code() == StatusCode::kUnavailable);
  CHECK(len == 0);
  CHECK(hal::uplink_receive(lxg::MutableByteSpan(buf), nullptr).code() == StatusCode::kInvalidArgument);
  const std::uint8_t hello[3] = {'h', 'i', '!'};
  const std::uint8_t big[9] = {};
  for (int i = 0; i < 4; ++i) CHECK(hal::sim::inject_uplink_datagram(i == 1 ? lxg::ByteSpan(big) : lxg::ByteSpan(hello)));
  CHECK_FALSE(hal::sim::inject_uplink_datagram(lxg::ByteSpan(hello)));  // queue full
  REQUIRE(hal::uplink_receive(lxg::MutableByteSpan(buf), &len).is_ok());
  CHECK(len == 3);
  CHECK(buf[2] == '!');
  CHECK(hal::uplink_receive(lxg::MutableByteSpan(buf), &len).code() == StatusCode::kResourceExhausted);
  CHECK(len == 9);
  const auto st = hal::uplink_status();
  CHECK(st.counters.rx_datagrams == 4);
  CHECK(st.counters.rx_dropped == 1);
  hal::sim::set_uplink_up(false);
  CHECK(hal::uplink_send(lxg::ByteSpan(hello)).code() == StatusCode::kUnavailable);
  CHECK(hal::uplink_status().counters.tx_refused_down == 1);
  CHECK_FALSE(hal::uplink_status().ready);
}

TEST_CASE("sim power: lidar switch and standby preconditions") {
  hal::sim::reset();
  CHECK_FALSE(hal::power_lidar_is_on());
  REQUIRE(hal::power_lidar(true).is_ok());
  REQUIRE(hal::power_lidar(true).is_ok());
  CHECK(hal::power_lidar_is_on());
  CHECK(hal::sim::lidar_switch_count() == 1);

  hal::WakeReason why = hal::WakeReason::kDeadline;
  CHECK(hal::power_standby_until_wake(1'000'000, &why).code() == StatusCode::kFailedPrecondition);
  CHECK(hal::clock_now_us() == 0);
  REQUIRE(hal::power_lidar(false).is_ok());
  CHECK(hal::power_standby_until_wake(1'000'000, nullptr).code() == StatusCode::kInvalidArgument);
  CHECK(hal::sim::standby_count() == 0);
}

TEST_CASE("sim power: standby sleeps to the deadline, or returns at once") {
  hal::sim::reset();
  hal::WakeReason why = hal::WakeReason::kTrainApproach;
  REQUIRE(hal::power_standby_until_wake(2'500'000, &why).is_ok());
  CHECK(why == hal::WakeReason::kDeadline);
  CHECK(hal::clock_now_us() == 2'500'000);
  CHECK(hal::sim::standby_count() == 1);
  CHECK(hal::sim::standby_total_us() == 2'500'000);

  // A deadline already reached: no sleep at all.
  REQUIRE(hal::power_standby_until_wake(2'000'000, &why).is_ok());
  CHECK(why == hal::WakeReason::kDeadline);
  CHECK(hal::clock_now_us() == 2'500'000);
  CHECK(hal::sim::standby_count() == 1);

  // The input already asserted: no sleep, and the train wins over a passed deadline.
  hal::sim::set_train_approach(true);
  CHECK(hal::power_train_approach());
  REQUIRE(hal::power_standby_until_wake(0, &why).is_ok());
  CHECK(why == hal::WakeReason::kTrainApproach);
  CHECK(hal::sim::standby_count() == 1);
}

TEST_CASE("sim power: a scheduled rising edge wakes standby at its time") {
  hal::sim::reset();
  hal::sim::schedule_train_approach(700'000, true);
  hal::sim::schedule_train_approach(300'000, false);  // a deassert does not wake (input already low)
  hal::WakeReason why = hal::WakeReason::kDeadline;
  REQUIRE(hal::power_standby_until_wake(5'000'000, &why).is_ok());
  CHECK(why == hal::WakeReason::kTrainApproach);
  CHECK(hal::clock_now_us() == 700'000);
  CHECK(hal::power_train_approach());

  // An edge after the deadline does not wake early; it happens later as time advances.
  hal::sim::set_train_approach(false);
  hal::sim::schedule_train_approach(9'000'000, true);
  REQUIRE(hal::power_standby_until_wake(8'000'000, &why).is_ok());
  CHECK(why == hal::WakeReason::kDeadline);
  CHECK(hal::clock_now_us() == 8'000'000);
  CHECK_FALSE(hal::power_train_approach());
  hal::sim::advance_us(999'999);
  CHECK_FALSE(hal::power_train_approach());
  hal::sim::advance_us(1);
  CHECK(hal::power_train_approach());

  // A pulse that rises and falls at the same instant still wakes the node (edges latch).
  hal::sim::set_train_approach(false);
  hal::sim::schedule_train_approach(10'000'000, true);
  hal::sim::schedule_train_approach(10'000'000, false);
  REQUIRE(hal::power_standby_until_wake(20'000'000, &why).is_ok());
  CHECK(why == hal::WakeReason::kTrainApproach);
  CHECK(hal::clock_now_us() == 10'000'000);
  CHECK_FALSE(hal::power_train_approach());
}

TEST_CASE("sim watchdog: write-once start, expiry when not fed, paused in standby") {
  hal::sim::reset();
  CHECK(hal::watchdog_start(0).code() == StatusCode::kInvalidArgument);
  CHECK(hal::watchdog_start(hal::kWatchdogMaxTimeoutMs + 1).code() == StatusCode::kInvalidArgument);
  CHECK_FALSE(hal::sim::watchdog_running());
  hal::watchdog_feed();  // harmless before start
  REQUIRE(hal::watchdog_start(1000).is_ok());
  CHECK(hal::watchdog_start(2000).code() == StatusCode::kFailedPrecondition);

  // Fed every 900 ms for a minute: never expires.
  for (int i = 0; i < 66; ++i) {
    hal::sim::advance_us(900'000);
    hal::watchdog_feed();
  }
  CHECK_FALSE(hal::sim::watchdog_expired());

  // Asleep for a minute: the watchdog is paused.
  hal::WakeReason why{};
  REQUIRE(hal::power_standby_until_wake(hal::clock_now_us() + 60'000'000, &why).is_ok());
  CHECK_FALSE(hal::sim::watchdog_expired());

  // Exactly the timeout is still in time; one microsecond more is not.
  hal::watchdog_feed();
  hal::sim::advance_us(1'000'000);
  CHECK_FALSE(hal::sim::watchdog_expired());
  hal::sim::advance_us(1);
  CHECK(hal::sim::watchdog_expired());
  hal::watchdog_feed();  // too late: expiry latches, like the reset it stands for
  CHECK(hal::sim::watchdog_expired());
  CHECK(hal::sim::watchdog_feed_count() == 69);
}

TEST_CASE("sim console: captures exactly what was written") {
  hal::sim::reset();
  hal::console_print("lxguard ");
  const char raw[] = {'a', '\0', 'b'};
  hal::console_write(raw, sizeof raw);
  hal::console_print("\n");
  CHECK(hal::sim::console_output() == std::string("lxguard a\0b\n", 12));
  hal::sim::clear_console();
  CHECK(hal::sim::console_output().empty());
}

TEST_CASE("sim reset: returns every part of the node to power-on") {
  hal::sim::reset();
  start_eth();
  REQUIRE(inject(frame_to(kNodeMac, 100)) == hal::sim::InjectResult::kQueued);
  hal::sim::advance_us(10);
  REQUIRE(hal::power_lidar(true).is_ok());
  hal::sim::set_train_approach(true);
  hal::sim::schedule_train_approach(100, false);
  const std::uint8_t one[1] = {1};
  REQUIRE(hal::uplink_send(lxg::ByteSpan(one)).is_ok());
  hal::console_print("x");
  REQUIRE(hal::watchdog_start(10).is_ok());

  hal::sim::reset();
  CHECK(hal::clock_now_us() == 0);
  CHECK(hal::sim::eth_pending() == 0);
  CHECK(inject(frame_to(kNodeMac, 100)) == hal::sim::InjectResult::kNotStarted);
  CHECK_FALSE(hal::power_lidar_is_on());
  CHECK_FALSE(hal::power_train_approach());
  hal::sim::advance_us(1000);
  CHECK_FALSE(hal::power_train_approach());  // the scheduled event is gone too
  CHECK(hal::sim::uplink_sent().empty());
  CHECK(hal::sim::console_output().empty());
  CHECK_FALSE(hal::sim::watchdog_running());
  CHECK_FALSE(hal::sim::watchdog_expired());
}

TEST_CASE("sim reboot: the node's clock and devices restart; the epoch store, the card and the world go on") {
  hal::sim::reset();
  const std::uint8_t image[3] = {1, 2, 3}, bundle[2] = {9, 8};
  hal::sim::set_image(lxg::ByteSpan(image));
  hal::sim::set_bundle(lxg::ByteSpan(bundle));
  hal::BootEpoch e;
  REQUIRE(hal::boot_epoch_advance(&e).is_ok());
  CHECK(e.value == 1);
  CHECK(e.restarted);
  CHECK(hal::boot_epoch_advance(&e).code() == StatusCode::kFailedPrecondition);
  CHECK(e.value == 1);
  start_eth();
  REQUIRE(hal::power_lidar(true).is_ok());
  REQUIRE(hal::watchdog_start(100).is_ok());
  hal::sim::schedule_train_approach(3000, true);
  const std::uint8_t one[1] = {1};
  REQUIRE(hal::uplink_send(lxg::ByteSpan(one)).is_ok());
  hal::console_print("before");
  hal::sim::advance_us(2000);

  hal::sim::reboot();
  CHECK(hal::sim::reboot_count() == 1);
  CHECK(hal::clock_now_us() == 0);
  CHECK(hal::sim::world_us() == 2000);
  CHECK_FALSE(hal::power_lidar_is_on());
  CHECK_FALSE(hal::sim::watchdog_running());
  CHECK(inject(frame_to(kNodeMac, 100)) == hal::sim::InjectResult::kNotStarted);
  CHECK(hal::boot_epoch() == 0);
  REQUIRE(hal::boot_epoch_advance(&e).is_ok());
  CHECK(e.value == 2);
  CHECK_FALSE(e.restarted);
  CHECK(hal::image_bound_part().size() == 3);
  CHECK(hal::bundle_slot().size() == 2);
  CHECK(hal::sim::uplink_sent().size() == 1);
  CHECK(hal::sim::console_output() == "before");
  hal::sim::advance_us(1000);  // world 3000: the scheduled input change, in world time
  CHECK(hal::power_train_approach());
  CHECK(hal::clock_now_us() == 1000);

  // A lost store restarts at 1; a failing one refuses.
  hal::sim::set_epoch_store(0, false);
  hal::sim::reboot();
  REQUIRE(hal::boot_epoch_advance(&e).is_ok());
  CHECK(e.value == 1);
  CHECK(e.restarted);
  hal::sim::set_epoch_store_fails(true);
  hal::sim::reboot();
  CHECK(hal::boot_epoch_advance(&e).code() == StatusCode::kDataLoss);
  CHECK(hal::boot_epoch() == 0);
  hal::sim::set_epoch_store(UINT32_MAX);
  hal::sim::set_epoch_store_fails(false);
  hal::sim::reboot();
  CHECK(hal::boot_epoch_advance(&e).code() == StatusCode::kResourceExhausted);
}

TEST_CASE("sim standby: the deadline is the node's clock after a reboot") {
  hal::sim::reset();
  hal::sim::advance_us(5000);
  hal::sim::reboot();
  hal::WakeReason why{};
  REQUIRE(hal::power_standby_until_wake(1000, &why).is_ok());
  CHECK(why == hal::WakeReason::kDeadline);
  CHECK(hal::clock_now_us() == 1000);
  CHECK(hal::sim::world_us() == 6000);
  CHECK(hal::power_standby_late_us() == 0);
}
