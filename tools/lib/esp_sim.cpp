// The simulated ESP-AT module: see esp_sim.h.
#include "tools/lib/esp_sim.h"

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>

namespace lxg::tools {
namespace {

const std::string kOk = "\r\nOK\r\n";
const std::string kError = "\r\nERROR\r\n";

bool starts_with(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

// Parses one AT string argument at s[*i] ("..." with backslash escapes); advances *i past it
// and a following comma.
bool quoted(const std::string& s, std::size_t* i, std::string* out) {
  if (*i >= s.size() || s[*i] != '"') return false;
  out->clear();
  for (++*i; *i < s.size(); ++*i) {
    if (s[*i] == '\\' && *i + 1 < s.size()) {
      out->push_back(s[++*i]);
    } else if (s[*i] == '"') {
      ++*i;
      if (*i < s.size() && s[*i] == ',') ++*i;
      return true;
    } else {
      out->push_back(s[*i]);
    }
  }
  return false;
}

}  // namespace

const char* esp_fault_name(EspFault f) {
  switch (f) {
    case EspFault::kDisconnect: return "disconnect";
    case EspFault::kError: return "error";
    case EspFault::kReboot: return "reboot";
    case EspFault::kSlow: return "slow";
    case EspFault::kPrompt: return "prompt";
  }
  return "unknown";
}

bool parse_esp_faults(const std::string& text, std::vector<EspFaultSpec>* out, std::string* error) {
  out->clear();
  std::size_t pos = 0;
  while (pos <= text.size() && !text.empty()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    pos = comma + 1;
    const std::size_t at = item.find('@'), plus = item.find('+');
    EspFaultSpec f;
    bool known = false;
    const std::string kind = item.substr(0, at);
    for (EspFault k : {EspFault::kDisconnect, EspFault::kError, EspFault::kReboot, EspFault::kSlow, EspFault::kPrompt})
      if (kind == esp_fault_name(k)) {
        f.kind = k;
        known = true;
      }
    char* end = nullptr;
    bool ok = known && at != std::string::npos && plus != std::string::npos && plus > at + 1 && plus + 1 < item.size();
    if (ok) {
      f.start_ms = std::strtoull(item.c_str() + at + 1, &end, 10);
      ok = end == item.c_str() + plus;
      f.duration_ms = std::strtoull(item.c_str() + plus + 1, &end, 10);
      ok = ok && *end == '\0';
    }
    if (!ok) {
      *error = "fault '" + item + "': expected KIND@START_MS+DURATION_MS, KIND one of disconnect, error, reboot, slow, prompt";
      return false;
    }
    out->push_back(f);
    if (comma == text.size()) break;
  }
  return true;
}

EspSim::EspSim(EspSimOptions options) : opt_(std::move(options)), fault_state_(opt_.faults.size()) {}

bool EspSim::active(EspFault f, std::uint64_t now_ms) const {
  if (!t0_set_) return false;
  for (const EspFaultSpec& s : opt_.faults)
    if (s.kind == f && now_ms >= t0_ms_ + s.start_ms && now_ms < t0_ms_ + s.start_ms + s.duration_ms) return true;
  return false;
}

void EspSim::say(const std::string& s, std::uint64_t now_ms) {
  std::uint64_t due = now_ms + (active(EspFault::kSlow, now_ms) ? opt_.slow_ms : 0);
  due = std::max(due, last_due_ms_);  // a slow answer holds back the ones after it
  last_due_ms_ = due;
  out_.emplace_back(due, s);
}

void EspSim::reboot(std::uint64_t now_ms, std::uint64_t silent_ms) {
  ++counters_.reboots;
  echo_ = true;
  joined_ = conn_open_ = false;
  line_.clear();
  data_left_ = 0;
  join_done_ms_ = 0;
  out_.clear();
  last_due_ms_ = now_ms;
  // The ROM bootloader prints at 74880 baud: at 115200 it arrives as noise.
  out_.emplace_back(now_ms, std::string("\r\n\x8e\xf2\x02\x1c\xfe rst:0x1 (POWERON_RESET),boot:0x13\r\n"));
  boot_done_ms_ = now_ms + std::max<std::uint64_t>(silent_ms, 1);
}

void EspSim::tick(std::uint64_t now_ms) {
  if (reset_at_ms_ != 0 && now_ms >= reset_at_ms_) {
    reset_at_ms_ = 0;
    reboot(now_ms, opt_.boot_ms);
  }
  if (boot_done_ms_ != 0 && now_ms >= boot_done_ms_) {
    boot_done_ms_ = 0;
    out_.emplace_back(std::max(now_ms, last_due_ms_), "\r\nready\r\n");
  }
  if (join_done_ms_ != 0 && now_ms >= join_done_ms_) {
    join_done_ms_ = 0;
    joined_ = join_ok_;
    say(join_answer_, now_ms);
  }
  if (!t0_set_) return;
  for (std::size_t i = 0; i < opt_.faults.size(); ++i) {
    const EspFaultSpec& f = opt_.faults[i];
    FaultState& st = fault_state_[i];
    const std::uint64_t start = t0_ms_ + f.start_ms, end = start + f.duration_ms;
    if (!st.started && now_ms >= start) {
      st.started = true;
      event(nlohmann::ordered_json{{"event", "fault_start"}, {"kind", esp_fault_name(f.kind)}, {"t_ms", now_ms},
                                   {"duration_ms", f.duration_ms}}.dump());
      if (f.kind == EspFault::kDisconnect && joined_) {
        joined_ = conn_open_ = false;
        say("WIFI DISCONNECT\r\n", now_ms);
      }
      if (f.kind == EspFault::kReboot) reboot(now_ms, f.duration_ms);
    }
    if (st.started && !st.ended && now_ms >= end) {
      st.ended = true;
      st.end_ms = now_ms;
      event(nlohmann::ordered_json{{"event", "fault_end"}, {"kind", esp_fault_name(f.kind)}, {"t_ms", now_ms}}.dump());
    }
  }
}

void EspSim::command(const std::string& line, std::uint64_t now_ms) {
  ++counters_.commands;
  if (echo_) say(line + "\r\r\n", now_ms);
  if (join_done_ms_ != 0) {  // still associating: ESP-AT discards the command
    ++counters_.busy;
    return say("busy p...\r\n", now_ms);
  }
  if (active(EspFault::kError, now_ms)) {
    ++counters_.errors;
    return say(kError, now_ms);
  }
  if (line == "AT") return say(kOk, now_ms);
  if (line == "ATE0" || line == "ATE1") {
    echo_ = line == "ATE1";
    return say(kOk, now_ms);
  }
  if (line == "AT+RST") {
    say(kOk, now_ms);
    reset_at_ms_ = std::max(now_ms, last_due_ms_) + 20;
    return;
  }
  if (line == "AT+CWMODE=1" || line == "AT+CIPDINFO=0") return say(kOk, now_ms);
  if (line == "AT+CIPMUX=0") {
    if (conn_open_) {
      ++counters_.errors;
      return say("link is builded" + kError, now_ms);
    }
    return say(kOk, now_ms);
  }
  if (starts_with(line, "AT+CWJAP=")) {
    std::size_t i = 9;
    std::string ssid, pass;
    if (!quoted(line, &i, &ssid) || !quoted(line, &i, &pass)) {
      ++counters_.errors;
      return say(kError, now_ms);
    }
    const bool ap_there = !active(EspFault::kDisconnect, now_ms) && ssid == opt_.ssid;
    join_ok_ = ap_there && pass == opt_.passphrase;
    if (joined_) say("WIFI DISCONNECT\r\n", now_ms);
    joined_ = conn_open_ = false;
    if (join_ok_) {
      ++counters_.joins;
      join_answer_ = "WIFI CONNECTED\r\nWIFI GOT IP\r\n" + kOk;
    } else {
      ++counters_.join_failures;
      join_answer_ = std::string(ap_there ? "+CWJAP:2" : "+CWJAP:3") + "\r\n\r\nFAIL\r\n";
    }
    join_done_ms_ = now_ms + opt_.join_ms;
    return;
  }
  if (starts_with(line, "AT+CIPSTART=")) {
    std::size_t i = 12;
    std::string type, ip;
    if (!quoted(line, &i, &type) || type != "UDP" || !quoted(line, &i, &ip) || !joined_) {
      ++counters_.errors;
      return say(kError, now_ms);
    }
    if (conn_open_) return say("ALREADY CONNECTED\r\n" + kError, now_ms);
    conn_open_ = true;
    if (!t0_set_) {
      t0_set_ = true;
      t0_ms_ = now_ms;
      event(nlohmann::ordered_json{{"event", "link_open"}, {"t_ms", now_ms}, {"remote", ip}}.dump());
    }
    return say("CONNECT\r\n" + kOk, now_ms);
  }
  if (starts_with(line, "AT+CIPSEND=")) {
    char* end = nullptr;
    const unsigned long n = std::strtoul(line.c_str() + 11, &end, 10);
    if (!conn_open_ || *end != '\0' || n == 0 || n > 2048) {
      ++counters_.errors;
      return say(kError, now_ms);
    }
    data_left_ = n;
    data_.clear();
    return say(active(EspFault::kPrompt, now_ms) ? kOk : kOk + "> ", now_ms);
  }
  if (line == "AT+CIPCLOSE") {
    if (!conn_open_) return say(kError, now_ms);
    conn_open_ = false;
    return say("CLOSED\r\n" + kOk, now_ms);
  }
  ++counters_.errors;
  say(kError, now_ms);
}

void EspSim::from_node(const std::uint8_t* data, std::size_t n, std::uint64_t now_ms) {
  tick(now_ms);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint8_t b = data[k];
    if (boot_done_ms_ != 0 || reset_at_ms_ != 0) continue;  // rebooting: the UART is not listened to
    if (data_left_ > 0) {
      data_.push_back(b);
      if (--data_left_ > 0) continue;
      say("\r\nRecv " + std::to_string(data_.size()) + " bytes\r\n", now_ms);
      if (joined_ && conn_open_) {
        datagrams_.push_back(data_);
        ++counters_.forwarded;
        for (std::size_t i = 0; i < opt_.faults.size(); ++i) {
          FaultState& st = fault_state_[i];
          if (st.started && !st.ended) ++st.forwarded_during;
          if (st.ended && !st.recovered) {
            st.recovered = true;
            st.recovery_ms = now_ms - st.end_ms;
            event(nlohmann::ordered_json{{"event", "recovered"}, {"kind", esp_fault_name(opt_.faults[i].kind)},
                                         {"t_ms", now_ms}, {"after_ms", st.recovery_ms}}.dump());
          }
        }
        say("\r\nSEND OK\r\n", now_ms);
      } else {
        ++counters_.send_fail;
        say("\r\nSEND FAIL\r\n", now_ms);
      }
      continue;
    }
    if (b == '\n') {
      std::string l = line_;
      line_.clear();
      if (!l.empty() && l.back() == '\r') l.pop_back();
      if (!l.empty()) command(l, now_ms);
    } else if (line_.size() < 4096) {
      line_.push_back(static_cast<char>(b));
    }
  }
}

void EspSim::from_train(const std::vector<std::uint8_t>& datagram, std::uint64_t now_ms) {
  tick(now_ms);
  if (!conn_open_ || boot_done_ms_ != 0 || datagram.empty()) {
    ++counters_.ipd_dropped;
    return;
  }
  ++counters_.ipd;
  say("\r\n+IPD," + std::to_string(datagram.size()) + ":" + std::string(datagram.begin(), datagram.end()), now_ms);
}

std::string EspSim::take_serial(std::uint64_t now_ms) {
  tick(now_ms);
  std::string s;
  while (!out_.empty() && out_.front().first <= now_ms) {
    s += out_.front().second;
    out_.pop_front();
  }
  return s;
}

std::vector<std::vector<std::uint8_t>> EspSim::take_datagrams() { return std::exchange(datagrams_, {}); }
std::vector<std::string> EspSim::take_events() { return std::exchange(events_, {}); }

std::uint64_t EspSim::next_due_ms() const {
  std::uint64_t t = UINT64_MAX;
  if (!out_.empty()) t = out_.front().first;
  for (std::uint64_t a : {join_done_ms_, boot_done_ms_, reset_at_ms_})
    if (a != 0) t = std::min(t, a);
  if (t0_set_)
    for (const EspFaultSpec& f : opt_.faults) {
      for (std::uint64_t a : {t0_ms_ + f.start_ms, t0_ms_ + f.start_ms + f.duration_ms}) t = std::min(t, a);
    }
  return t;
}

std::string EspSim::summary_json() const {
  nlohmann::ordered_json faults = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < opt_.faults.size(); ++i) {
    const FaultState& st = fault_state_[i];
    nlohmann::ordered_json f{{"kind", esp_fault_name(opt_.faults[i].kind)},
                             {"start_ms", opt_.faults[i].start_ms},
                             {"duration_ms", opt_.faults[i].duration_ms},
                             {"happened", st.ended},
                             {"forwarded_during", st.forwarded_during}};
    if (st.recovered) {
      f["recovery_ms"] = st.recovery_ms;
    } else {
      f["recovery_ms"] = nullptr;
    }
    faults.push_back(f);
  }
  const EspSimCounters& c = counters_;
  return nlohmann::ordered_json{{"event", "summary"},        {"commands", c.commands},
                                {"forwarded", c.forwarded},  {"send_fail", c.send_fail},
                                {"errors", c.errors},        {"busy", c.busy},
                                {"joins", c.joins},          {"join_failures", c.join_failures},
                                {"reboots", c.reboots},      {"ipd", c.ipd},
                                {"ipd_dropped", c.ipd_dropped}, {"faults", faults}}
      .dump();
}

}  // namespace lxg::tools
