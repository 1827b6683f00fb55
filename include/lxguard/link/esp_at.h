// ESP-AT driver: the node's Wi-Fi uplink through an ESP32 running Espressif's AT firmware, on a
// UART. Portable: it sees the UART only as a non-blocking ByteStream, and time only as the
// `now_us` its caller passes in, so the same code runs on the boards and against a scripted
// fake module in the unit tests.
//
// The exchange it drives (ESP-AT command set, "Basic", "Wi-Fi" and "TCP/IP" AT commands):
//   AT+RST            -> OK ... "ready"              reset (also at any failure streak)
//   AT, ATE0          -> OK                           probe, echo off
//   AT+CWMODE=1       -> OK                           station mode
//   AT+CIPMUX=0       -> OK                           single connection: +IPD,<len>:<data>
//   AT+CWJAP="s","p"  -> [WIFI CONNECTED, WIFI GOT IP] OK | [+CWJAP:<code>] FAIL|ERROR
//   AT+CIPSTART="UDP","a.b.c.d",<port>,<local port>,0 -> [CONNECT] OK | ALREADY CONNECTED ERROR
//   AT+CIPSEND=<len>  -> OK then '>' (no line end); <len> data bytes -> [Recv <len> bytes] SEND OK|FAIL
// (Espressif's "ESP-AT User Guide", docs.espressif.com/projects/esp-at: "Basic AT Commands",
// "Wi-Fi AT Commands", "TCP/IP AT Commands" and the TCP/IP examples) and, at any time, the
// unsolicited lines: "ready" (the module rebooted), "WIFI DISCONNECT",
// "CLOSED", "+IPD,<len>:<data>" (a datagram from the train side, <data> binary), and the
// "busy p..." / "busy s..." answers to a command sent while the module was still working.
//
// The driver never waits: one command is in flight at a time, each with a deadline; poll() reads
// what the UART has, advances the state machine and writes what the UART takes. A failure is
// an explicit state (kBackoff) with an exponential backoff, then the step that fits: re-probe,
// re-join, re-open, or a module reset after repeated failures. Messages queued when the link
// drops are discarded and counted: an alert late by seconds is worse than none (the receiver
// would reject it as stale), and the train already treats the silence as an alarm.
//
// Threading: not ISR-safe; one thread (the main loop) calls every member.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/link/link_status.h"

namespace lxg {

// The UART as the driver needs it. Both calls return at once.
class ByteStream {
 public:
  // Copies up to buf.size() received bytes into buf; returns how many (0: none waiting).
  virtual std::size_t read(MutableByteSpan buf) = 0;
  // Takes up to data.size() bytes for transmission; returns how many it took (0: full).
  virtual std::size_t write(ByteSpan data) = 0;

 protected:
  ~ByteStream() = default;  // not owned through this interface
};

// Largest datagram either way: a UDP payload in a 1500-byte MTU (= hal::kMaxUplinkBytes).
// ESP-AT's own AT+CIPSEND limit is 2048.
inline constexpr std::size_t kEspMaxDatagramBytes = 1472;
// Queue depths. Four alerts are 200 ms at 20 sweeps/s: deeper would only hold alerts past the
// receiver's freshness window (message.h, 500 ms).
inline constexpr std::size_t kEspTxQueueDatagrams = 4;
inline constexpr std::size_t kEspRxQueueDatagrams = 4;
inline constexpr std::size_t kEspSsidBytes = 32;        // 802.11 SSID limit
inline constexpr std::size_t kEspPassphraseBytes = 64;  // WPA2 passphrase limit (63) + 1 for PSK hex
inline constexpr std::size_t kEspLineBytes = 128;       // longest response line kept

struct EspAtConfig {
  // Credentials from the site bundle. NUL-terminated; the SSID must not be empty; an empty
  // passphrase joins an open network.
  char ssid[kEspSsidBytes + 1] = {};
  char passphrase[kEspPassphraseBytes + 1] = {};
  std::uint32_t train_ip = 0;       // host order, e.g. 0xC0A80201 = 192.168.2.1
  std::uint16_t train_port = 47800;
  std::uint16_t local_port = 47801;  // the node's UDP port: the train side answers to it
  // Deadlines (microseconds). ESP-AT's own AT+CWJAP timeout is 15 s by default.
  std::uint32_t boot_timeout_us = 3000000;     // AT+RST until "ready"
  std::uint32_t command_timeout_us = 1000000;  // AT, ATE0, CWMODE, CIPMUX, CIPSEND's OK
  std::uint32_t join_timeout_us = 20000000;
  std::uint32_t open_timeout_us = 5000000;
  // CIPSEND's OK until '>': the module sends them together, so a late '>' is a lost one, and
  // the wait adds to the alert's delay (see max_age_us).
  std::uint32_t prompt_timeout_us = 150000;
  std::uint32_t send_timeout_us = 1000000;     // data written until SEND OK
  std::uint32_t busy_retry_us = 100000;        // wait after "busy p..." before repeating
  std::uint32_t backoff_min_us = 100000;       // first backoff; doubles per consecutive failure
  std::uint32_t backoff_max_us = 1000000;      // bounds the recovery time after a fault ends
  // A queued datagram older than this is discarded unsent (tx_expired): the train rejects an
  // alert delayed by more than its freshness window (message.h, 500 ms) anyway, and a slow
  // module must not turn the queue into a delay line. Budget: 200 ms queued + a lost prompt's
  // 150 ms + the exchange stays inside the 500 ms window.
  std::uint32_t max_age_us = 200000;
};

// Ok, or the first bad field: empty SSID, unterminated strings, train_ip or a port zero,
// a zero timeout, backoff_min_us > backoff_max_us.
Status validate(const EspAtConfig& c);

class EspAt {
 public:
  // Starts from a module reset. `stream` must outlive the driver. Restarts a running driver
  // (queues emptied, counters kept). Returns kInvalidArgument with validate()'s reason, and
  // then leaves the driver as it was.
  Status init(const EspAtConfig& config, ByteStream* stream, std::uint64_t now_us);

  // Does the work that is due: reads the UART, handles responses, notifications and deadlines,
  // writes what the UART takes. Bounded work per call (kPollReadBytes received bytes at most);
  // call it every main-loop iteration. `now_us` must not go backwards.
  void poll(std::uint64_t now_us);

  // Queues one datagram, stamped with the last poll's time; `message` is copied, the caller
  // keeps its buffer.
  //   kOk                 queued (sent by later polls; SEND OK counts it in tx_sent)
  //   kInvalidArgument    empty or longer than kEspMaxDatagramBytes
  //   kUnavailable        not ready (counted in tx_refused_down)
  //   kResourceExhausted  queue full (counted in tx_queue_full): never waits for room
  Status send(ByteSpan message);

  // Takes the oldest datagram from the train side, as eth_receive does with frames:
  //   kOk                 copied; *len = its length (1..kEspMaxDatagramBytes)
  //   kUnavailable        none waiting; *len = 0
  //   kResourceExhausted  longer than buf: dropped, *len = its length
  //   kInvalidArgument    len is null
  Status receive(MutableByteSpan buf, std::size_t* len);

  // True in kReady with the association and connection believed up: a send will be attempted.
  bool ready() const { return state_ == LinkState::kReady && !lost_; }
  LinkStatus status() const;
  std::size_t tx_pending() const { return tx_count_; }

  static constexpr std::size_t kPollReadBytes = 4096;

 private:
  // What the command in flight is (the table of expected answers is in esp_at.cpp).
  enum class Step : std::uint8_t {
    kIdle, kReset, kAt, kEchoOff, kStationMode, kSingleConn, kJoin, kOpen, kSendLength,
    kSendPrompt, kSendData, kWait,
  };
  struct Datagram {
    std::uint64_t queued_us;
    std::uint16_t len;
    std::uint8_t bytes[kEspMaxDatagramBytes];
  };

  void start(Step step, std::uint64_t now_us);
  void issue(Step step, std::uint64_t now_us);
  void on_line(const char* line, std::size_t n, std::uint64_t now_us);
  void on_final(bool ok, std::uint64_t now_us);
  void on_timeout(std::uint64_t now_us);
  void wait(Step then, std::uint32_t for_us, std::uint64_t now_us);
  void fail(LinkReason why, Step retry_from, std::uint64_t now_us);
  void after_exchange(std::uint64_t now_us);
  void enter(LinkState s, std::uint64_t now_us);
  void link_lost(LinkReason why, Step resume, std::uint64_t now_us);
  void begin_ipd();
  void feed(std::uint8_t b, std::uint64_t now_us);
  void pump();
  void drop_head(bool failed);

  EspAtConfig config_{};
  ByteStream* stream_ = nullptr;
  LinkState state_ = LinkState::kOff;
  LinkReason reason_ = LinkReason::kNone;
  LinkCounters counters_{};
  std::uint64_t state_since_us_ = 0;

  Step step_ = Step::kIdle;
  Step after_wait_ = Step::kIdle;     // what kWait (backoff, busy retry) leads to
  std::uint64_t deadline_us_ = 0;
  std::uint64_t last_poll_us_ = 0;
  std::uint32_t failures_ = 0;        // consecutive, for the backoff
  std::uint32_t probe_failures_ = 0;  // consecutive, for the reset decision
  std::uint32_t open_failures_ = 0;
  std::uint32_t busy_streak_ = 0;     // "busy" answers in a row to busy_step_
  Step busy_step_ = Step::kIdle;
  bool inflight_ = false;             // the head datagram is in its CIPSEND exchange
  bool lost_ = false;                 // association or connection lost during an exchange
  Step lost_resume_ = Step::kIdle;    // where to resume when the exchange ends
  std::uint8_t join_code_ = 0;        // +CWJAP:<code> seen during the join
  bool already_connected_ = false;    // "ALREADY CONNECTED" seen during the open

  // Output: a command line, or the payload of the head datagram, written as the UART takes it.
  char out_line_[kEspLineBytes * 3] = {};
  const std::uint8_t* out_ = nullptr;
  std::size_t out_len_ = 0;

  // Input: the current line, or the payload of a +IPD in progress.
  char line_[kEspLineBytes] = {};
  std::size_t line_len_ = 0;
  bool line_overflow_ = false;
  std::size_t ipd_left_ = 0;
  bool ipd_keep_ = false;
  Datagram* ipd_slot_ = nullptr;

  Datagram tx_[kEspTxQueueDatagrams] = {};
  std::size_t tx_head_ = 0, tx_count_ = 0;
  Datagram rx_[kEspRxQueueDatagrams] = {};
  std::size_t rx_head_ = 0, rx_count_ = 0;
};

}  // namespace lxg
