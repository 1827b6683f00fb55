// A simulated ESP32 running ESP-AT: the module's side of the AT protocol, for `lxguard esp-sim`
// (which puts it on a socket QEMU's UART1 connects to) and for host tests that run the node's
// ESP-AT driver against it in-process. Time is passed in (milliseconds); no I/O happens here.
//
// What it models (the subset the node uses, with the answers ESP-AT gives): AT, ATE0/ATE1,
// AT+RST (OK, boot noise, "ready"), AT+CWMODE, AT+CIPMUX (ERROR while a connection is open),
// AT+CWJAP (checks the credentials: +CWJAP:2 / +CWJAP:3 and FAIL, "busy p..." to commands sent
// while it associates), AT+CIPSTART="UDP" (ALREADY CONNECTED), AT+CIPSEND=<n> with the '>' prompt
// and "Recv <n> bytes" / "SEND OK", AT+CIPCLOSE, and "+IPD,<n>:<data>" for each datagram from the
// train side. Anything else is ERROR.
//
// Faults, scheduled in ms after the node first opened its UDP connection (so a slow boot does
// not eat them), each for a duration:
//   disconnect  "WIFI DISCONNECT", then the access point is gone: joins fail with +CWJAP:3
//   error       every command answers ERROR
//   reboot      boot noise, silence (input ignored) for the duration, then "ready", state lost
//   slow        every answer is delayed by slow_ms
//   prompt      AT+CIPSEND answers OK but the '>' never arrives (the module still takes the data)
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace lxg::tools {

enum class EspFault { kDisconnect, kError, kReboot, kSlow, kPrompt };
const char* esp_fault_name(EspFault f);

struct EspFaultSpec {
  EspFault kind = EspFault::kError;
  std::uint64_t start_ms = 0;     // after the first connection opened
  std::uint64_t duration_ms = 0;
};

// "KIND@START_MS+DURATION_MS", e.g. "disconnect@3000+2000"; a comma-separated list for the
// plural. False with *error naming the bad item.
bool parse_esp_faults(const std::string& text, std::vector<EspFaultSpec>* out, std::string* error);

struct EspSimOptions {
  std::string ssid = "lxguard-test";
  std::string passphrase = "level-crossing";
  std::uint32_t join_ms = 300;   // association time
  std::uint32_t boot_ms = 300;   // AT+RST until "ready"
  std::uint32_t slow_ms = 60;    // extra delay per answer during a "slow" fault
  std::vector<EspFaultSpec> faults;
};

struct EspSimCounters {
  std::uint64_t commands = 0, errors = 0, busy = 0, forwarded = 0, send_fail = 0;
  std::uint64_t ipd = 0, ipd_dropped = 0, reboots = 0, joins = 0, join_failures = 0;
};

class EspSim {
 public:
  explicit EspSim(EspSimOptions options);

  // Bytes from the node (the UART's RX line of the module).
  void from_node(const std::uint8_t* data, std::size_t n, std::uint64_t now_ms);
  void from_node(const std::string& s, std::uint64_t now_ms) {
    from_node(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), now_ms);
  }
  // A datagram from the train side: +IPD to the node if a connection is open, else dropped.
  void from_train(const std::vector<std::uint8_t>& datagram, std::uint64_t now_ms);
  // Applies the fault schedule and finishes timed actions (joins, reboots) due by now_ms.
  void tick(std::uint64_t now_ms);

  std::string take_serial(std::uint64_t now_ms);              // bytes due to the node
  std::vector<std::vector<std::uint8_t>> take_datagrams();    // payloads to forward to the train
  std::vector<std::string> take_events();                     // JSON Lines (faults, recoveries)
  std::uint64_t next_due_ms() const;                          // earliest pending output or action
  const EspSimCounters& counters() const { return counters_; }
  bool connection_open() const { return conn_open_; }
  std::string summary_json() const;

 private:
  void say(const std::string& s, std::uint64_t now_ms);
  void command(const std::string& line, std::uint64_t now_ms);
  void reboot(std::uint64_t now_ms, std::uint64_t silent_ms);
  bool active(EspFault f, std::uint64_t now_ms) const;
  void event(const std::string& json) { events_.push_back(json); }

  EspSimOptions opt_;
  EspSimCounters counters_;
  std::deque<std::pair<std::uint64_t, std::string>> out_;
  std::uint64_t last_due_ms_ = 0;
  std::vector<std::vector<std::uint8_t>> datagrams_;
  std::vector<std::string> events_;

  bool echo_ = true, joined_ = false, conn_open_ = false;
  std::string line_;
  std::size_t data_left_ = 0;
  std::vector<std::uint8_t> data_;
  std::uint64_t join_done_ms_ = 0;     // 0: no join in progress
  bool join_ok_ = false;
  std::string join_answer_;
  std::uint64_t boot_done_ms_ = 0;     // 0: not booting; input ignored until then
  std::uint64_t reset_at_ms_ = 0;      // AT+RST: reboot when its OK has gone out

  bool t0_set_ = false;
  std::uint64_t t0_ms_ = 0;
  struct FaultState {
    bool started = false, ended = false, recovered = false;
    std::uint64_t end_ms = 0;
    std::uint64_t forwarded_during = 0;
    std::uint64_t recovery_ms = 0;
  };
  std::vector<FaultState> fault_state_;
};

}  // namespace lxg::tools
