// The uplink's state as the application reports it: one enum for where the link is, one for
// why it last left (or failed to reach) "ready", and counters that only grow. The node puts a
// snapshot in every heartbeat, so the train side learns why it heard nothing, once it hears again.
//
// Shared by the ESP-AT driver (esp_at.h), hal/uplink.h and the host simulation; no behaviour here.
#pragma once

#include <cstdint>

namespace lxg {

// Where the link is. Only kReady carries messages; every other state is "down" for the node.
enum class LinkState : std::uint8_t {
  kOff = 0,        // not initialised
  kResetting = 1,  // module reset sent, waiting for its "ready"
  kProbing = 2,    // AT / ATE0 / station mode / single connection: is the module there and sane
  kJoining = 3,    // AT+CWJAP: associating with the access point
  kOpening = 4,    // AT+CIPSTART: the UDP "connection" to the train side
  kReady = 5,      // messages go out (a send may be in flight)
  kBackoff = 6,    // waiting before the next attempt, after a failure
};
inline constexpr std::uint8_t kLinkStateCount = 7;

// Why the link last left kReady, or why the current attempt failed. kNone until a first failure.
enum class LinkReason : std::uint8_t {
  kNone = 0,
  kTimeout = 1,         // a command got no final answer in time
  kError = 2,           // the module answered ERROR
  kBusy = 3,            // the module kept answering "busy p..." / "busy s..."
  kModuleReboot = 4,    // the module printed "ready" unasked: it rebooted, all its state is gone
  kWifiDisconnect = 5,  // "WIFI DISCONNECT": the association dropped
  kJoinTimeout = 6,     // +CWJAP:1
  kJoinPassword = 7,    // +CWJAP:2 wrong password
  kJoinNoAp = 8,        // +CWJAP:3 access point not found
  kJoinFailed = 9,      // +CWJAP:4, or FAIL without a code
  kClosed = 10,         // "CLOSED": the UDP connection went away
  kPromptLost = 11,     // no '>' after AT+CIPSEND
  kSendFailed = 12,     // "SEND FAIL", or ERROR after the data
  kGarbled = 13,        // a line longer than the driver's buffer: bytes were lost on the UART
};
inline constexpr std::uint8_t kLinkReasonCount = 14;

// Counters since init; saturating (UINT32_MAX means "at least that many").
struct LinkCounters {
  // Transmit path.
  std::uint32_t tx_sent = 0;          // datagrams the module confirmed ("SEND OK")
  std::uint32_t tx_queue_full = 0;    // sends refused because the queue was full (the flood)
  std::uint32_t tx_refused_down = 0;  // sends refused because the link was not ready
  std::uint32_t tx_failed = 0;        // datagrams lost in the exchange (SEND FAIL, ERROR, timeout)
  std::uint32_t tx_flushed = 0;       // queued datagrams discarded when the link dropped
  std::uint32_t tx_expired = 0;       // queued longer than max_age_us: discarded unsent
  // Receive path (+IPD).
  std::uint32_t rx_datagrams = 0;     // delivered to uplink_receive's queue
  std::uint32_t rx_dropped = 0;       // lost because the receive queue was full
  std::uint32_t rx_oversize = 0;      // longer than the driver's slot: skipped
  std::uint32_t rx_malformed = 0;     // +IPD header that does not parse
  // Link events.
  std::uint32_t link_ups = 0;         // entries into kReady
  std::uint32_t link_downs = 0;       // exits from kReady
  std::uint32_t timeouts = 0;
  std::uint32_t errors = 0;           // ERROR / FAIL final answers
  std::uint32_t busy = 0;             // "busy p..." / "busy s..." answers
  std::uint32_t reboots = 0;          // unasked "ready"
  std::uint32_t disconnects = 0;      // "WIFI DISCONNECT"
  std::uint32_t join_failures = 0;
  std::uint32_t prompts_lost = 0;
  std::uint32_t resets = 0;           // resets the driver itself ordered (AT+RST)
  std::uint32_t garbled_lines = 0;    // lines too long for the line buffer
};

struct LinkStatus {
  LinkState state = LinkState::kOff;
  LinkReason reason = LinkReason::kNone;  // of the last failure
  bool ready = false;                     // = the driver's ready(): sends are accepted
  std::uint64_t state_since_us = 0;       // when the current state began (caller's clock)
  LinkCounters counters;
};

constexpr const char* link_state_name(LinkState s) {
  switch (s) {
    case LinkState::kOff: return "off";
    case LinkState::kResetting: return "resetting";
    case LinkState::kProbing: return "probing";
    case LinkState::kJoining: return "joining";
    case LinkState::kOpening: return "opening";
    case LinkState::kReady: return "ready";
    case LinkState::kBackoff: return "backoff";
  }
  return "unknown";
}

constexpr const char* link_reason_name(LinkReason r) {
  switch (r) {
    case LinkReason::kNone: return "none";
    case LinkReason::kTimeout: return "timeout";
    case LinkReason::kError: return "error";
    case LinkReason::kBusy: return "busy";
    case LinkReason::kModuleReboot: return "module_reboot";
    case LinkReason::kWifiDisconnect: return "wifi_disconnect";
    case LinkReason::kJoinTimeout: return "join_timeout";
    case LinkReason::kJoinPassword: return "join_password";
    case LinkReason::kJoinNoAp: return "join_no_ap";
    case LinkReason::kJoinFailed: return "join_failed";
    case LinkReason::kClosed: return "closed";
    case LinkReason::kPromptLost: return "prompt_lost";
    case LinkReason::kSendFailed: return "send_failed";
    case LinkReason::kGarbled: return "garbled";
  }
  return "unknown";
}

}  // namespace lxg
