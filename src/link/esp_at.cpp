// ESP-AT driver: see include/lxguard/link/esp_at.h for the exchange and the contract.
#include "lxguard/link/esp_at.h"

#include <cstring>

namespace lxg {
namespace {

void inc(std::uint32_t& c, std::uint32_t n = 1) { c = c > UINT32_MAX - n ? UINT32_MAX : c + n; }

// Consecutive probe failures (no sane answer to AT..CIPMUX) before the driver resets the module:
// a module that answers nothing or garbage will not be talked round by more probes.
constexpr std::uint32_t kProbeFailuresBeforeReset = 3;
// CIPSTART failures before the driver suspects the association and joins again.
constexpr std::uint32_t kOpenFailuresBeforeJoin = 3;
// "busy p..." answers in a row before the driver gives up waiting and counts a failure.
constexpr std::uint32_t kMaxBusyStreak = 10;
// +IPD lengths above this are not a datagram ESP-AT would deliver: the header is garbled.
constexpr std::size_t kMaxIpdBytes = 65535;

bool equals(const char* line, std::size_t n, const char* text) {
  const std::size_t m = std::strlen(text);
  return n == m && std::memcmp(line, text, m) == 0;
}
bool starts_with(const char* line, std::size_t n, const char* text) {
  const std::size_t m = std::strlen(text);
  return n >= m && std::memcmp(line, text, m) == 0;
}

// Appends into a fixed buffer; the caller sized it for the worst case (escaped credentials).
class Text {
 public:
  Text(char* buf, std::size_t cap) : buf_(buf), cap_(cap) {}
  Text& str(const char* s) {
    while (*s != '\0') put(*s++);
    return *this;
  }
  // A quoted AT string argument: ESP-AT wants '"', ',' and '\' escaped with a backslash.
  Text& quoted(const char* s) {
    put('"');
    for (; *s != '\0'; ++s) {
      if (*s == '"' || *s == ',' || *s == '\\') put('\\');
      put(*s);
    }
    put('"');
    return *this;
  }
  Text& u32(std::uint32_t v) {
    char digits[10];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (n > 0) put(digits[--n]);
    return *this;
  }
  Text& ipv4(std::uint32_t ip) {
    return u32(ip >> 24).str(".").u32((ip >> 16) & 0xFF).str(".").u32((ip >> 8) & 0xFF).str(".").u32(ip & 0xFF);
  }
  std::size_t size() const { return len_; }

 private:
  void put(char c) {
    if (len_ + 1 < cap_) buf_[len_++] = c;
  }
  char* buf_;
  std::size_t cap_;
  std::size_t len_ = 0;
};

bool terminated(const char* s, std::size_t cap) { return std::memchr(s, '\0', cap) != nullptr; }

}  // namespace

Status validate(const EspAtConfig& c) {
  if (!terminated(c.ssid, sizeof c.ssid)) return Status(StatusCode::kInvalidArgument, "esp_at: ssid longer than 32 bytes");
  if (c.ssid[0] == '\0') return Status(StatusCode::kInvalidArgument, "esp_at: ssid is empty");
  if (!terminated(c.passphrase, sizeof c.passphrase))
    return Status(StatusCode::kInvalidArgument, "esp_at: passphrase longer than 64 bytes");
  if (c.train_ip == 0) return Status(StatusCode::kInvalidArgument, "esp_at: train_ip is 0.0.0.0");
  if (c.train_port == 0 || c.local_port == 0) return Status(StatusCode::kInvalidArgument, "esp_at: a port is 0");
  if (c.boot_timeout_us == 0 || c.command_timeout_us == 0 || c.join_timeout_us == 0 || c.open_timeout_us == 0 ||
      c.prompt_timeout_us == 0 || c.send_timeout_us == 0 || c.busy_retry_us == 0 || c.backoff_min_us == 0 ||
      c.max_age_us == 0)
    return Status(StatusCode::kInvalidArgument, "esp_at: a timeout is 0");
  if (c.backoff_min_us > c.backoff_max_us)
    return Status(StatusCode::kInvalidArgument, "esp_at: backoff_min_us above backoff_max_us");
  return Status::ok();
}

Status EspAt::init(const EspAtConfig& config, ByteStream* stream, std::uint64_t now_us) {
  if (stream == nullptr) return Status(StatusCode::kInvalidArgument, "esp_at: stream is null");
  Status st = validate(config);
  if (!st.is_ok()) return st;
  config_ = config;
  stream_ = stream;
  last_poll_us_ = now_us;
  tx_head_ = tx_count_ = rx_head_ = rx_count_ = 0;
  inflight_ = false;
  line_len_ = 0;
  line_overflow_ = false;
  ipd_left_ = 0;
  out_len_ = 0;
  lost_ = false;
  failures_ = probe_failures_ = open_failures_ = busy_streak_ = 0;
  state_ = LinkState::kOff;
  start(Step::kReset, now_us);
  return Status::ok();
}

// ---------------------------------------------------------------------------------------------
// Output

void EspAt::pump() {
  while (out_len_ > 0) {
    const std::size_t n = stream_->write(ByteSpan(out_, out_len_));
    if (n == 0) return;
    out_ += n;
    out_len_ -= n;
  }
}

void EspAt::enter(LinkState s, std::uint64_t now_us) {
  if (s == state_) return;
  if (state_ == LinkState::kReady) {
    inc(counters_.link_downs);
    // Keep only the datagram in the middle of its exchange: it is dropped or confirmed there.
    const std::size_t keep = inflight_ ? 1 : 0;
    inc(counters_.tx_flushed, static_cast<std::uint32_t>(tx_count_ - keep));
    tx_count_ = keep;
  }
  if (s == LinkState::kReady) inc(counters_.link_ups);
  state_ = s;
  state_since_us_ = now_us;
}

void EspAt::drop_head(bool failed) {
  inflight_ = false;
  if (tx_count_ == 0) return;
  tx_head_ = (tx_head_ + 1) % kEspTxQueueDatagrams;
  --tx_count_;
  if (failed) inc(counters_.tx_failed);
}

// Issues the command of `step` (the table of what each step sends; on_final has what it expects).
void EspAt::start(Step step, std::uint64_t now_us) {
  if (inflight_ && step != Step::kSendLength) drop_head(true);  // an exchange abandoned
  if (step != busy_step_) busy_streak_ = 0;
  step_ = step;
  Text t(out_line_, sizeof out_line_);
  std::uint32_t timeout_us = config_.command_timeout_us;
  switch (step) {
    case Step::kReset:
      t.str("AT+RST\r\n");
      inc(counters_.resets);
      timeout_us = config_.boot_timeout_us;
      enter(LinkState::kResetting, now_us);
      break;
    case Step::kAt:
      t.str("AT\r\n");
      enter(LinkState::kProbing, now_us);
      break;
    case Step::kEchoOff:
      t.str("ATE0\r\n");  // the echo would otherwise come back as lines to parse
      break;
    case Step::kStationMode:
      t.str("AT+CWMODE=1\r\n");
      break;
    case Step::kSingleConn:
      t.str("AT+CIPMUX=0\r\n");  // one connection: +IPD,<len>:<data>, AT+CIPSEND=<len>
      break;
    case Step::kJoin:
      t.str("AT+CWJAP=").quoted(config_.ssid).str(",").quoted(config_.passphrase).str("\r\n");
      join_code_ = 0;
      timeout_us = config_.join_timeout_us;
      enter(LinkState::kJoining, now_us);
      break;
    case Step::kOpen:
      t.str("AT+CIPSTART=\"UDP\",\"").ipv4(config_.train_ip).str("\",").u32(config_.train_port).str(",");
      t.u32(config_.local_port).str(",0\r\n");  // mode 0: the remote end stays fixed
      already_connected_ = false;
      timeout_us = config_.open_timeout_us;
      enter(LinkState::kOpening, now_us);
      break;
    case Step::kSendLength:
      t.str("AT+CIPSEND=").u32(tx_[tx_head_].len).str("\r\n");
      inflight_ = true;
      break;
    case Step::kSendPrompt:
    case Step::kSendData:
    case Step::kIdle:
    case Step::kWait:
      return;  // not commands: entered by on_line/on_timeout
  }
  out_ = reinterpret_cast<const std::uint8_t*>(out_line_);
  out_len_ = t.size();
  deadline_us_ = now_us + timeout_us;
  pump();
}

// ---------------------------------------------------------------------------------------------
// Failures and recovery

void EspAt::wait(Step then, std::uint32_t for_us, std::uint64_t now_us) {
  step_ = Step::kWait;
  after_wait_ = then;
  deadline_us_ = now_us + for_us;
}

void EspAt::fail(LinkReason why, Step retry_from, std::uint64_t now_us) {
  reason_ = why;
  if (inflight_) drop_head(true);
  lost_ = false;
  if (retry_from == Step::kAt && ++probe_failures_ >= kProbeFailuresBeforeReset) {
    probe_failures_ = 0;
    retry_from = Step::kReset;
  }
  const std::uint32_t shift = failures_ < 16 ? failures_ : 16;
  inc(failures_);
  std::uint64_t backoff_us = static_cast<std::uint64_t>(config_.backoff_min_us) << shift;
  if (backoff_us > config_.backoff_max_us) backoff_us = config_.backoff_max_us;
  enter(LinkState::kBackoff, now_us);
  wait(retry_from, static_cast<std::uint32_t>(backoff_us), now_us);
}

// The association or the connection went away: the link is down from now on. An exchange in
// flight is left to finish (the module expects its data, or owes its answer); then `resume`.
void EspAt::link_lost(LinkReason why, Step resume, std::uint64_t now_us) {
  reason_ = why;
  const bool exchanging = step_ == Step::kSendLength || step_ == Step::kSendPrompt || step_ == Step::kSendData ||
                          step_ == Step::kOpen;
  enter(resume == Step::kJoin ? LinkState::kJoining : LinkState::kOpening, now_us);
  if (exchanging) {
    if (!lost_ || resume == Step::kJoin) lost_resume_ = resume;
    lost_ = true;
  } else if (step_ == Step::kWait) {
    if (after_wait_ == Step::kOpen || after_wait_ == Step::kSendLength || resume == Step::kJoin) after_wait_ = resume;
    state_ = LinkState::kBackoff;
  } else if (step_ == Step::kIdle) {
    start(resume, now_us);
  }
}

// An exchange ended (answered or confirmed): next is either the resumption after a loss seen
// during it, or idle in kReady.
void EspAt::after_exchange(std::uint64_t now_us) {
  step_ = Step::kIdle;
  if (lost_) {
    lost_ = false;
    start(lost_resume_, now_us);
  }
}

void EspAt::on_timeout(std::uint64_t now_us) {
  switch (step_) {
    case Step::kWait:
      start(after_wait_, now_us);
      return;
    case Step::kReset:
      start(Step::kAt, now_us);  // no "ready": perhaps it never went down; the probe will tell
      return;
    case Step::kSendPrompt:
      // The prompt is one byte without a line end: if it alone was lost the module now waits
      // for exactly these bytes, and sending them completes the exchange. If the module never
      // took the command, it reads them as command lines and answers ERROR. Residual risk, for
      // review: a payload holding a line that is itself a valid AT command would be executed;
      // an alert starts with "LXGA", and only bytes after a '\n' inside it could do that.
      inc(counters_.prompts_lost);
      reason_ = LinkReason::kPromptLost;
      step_ = Step::kSendData;
      out_ = tx_[tx_head_].bytes;
      out_len_ = tx_[tx_head_].len;
      deadline_us_ = now_us + config_.send_timeout_us;
      pump();
      return;
    case Step::kIdle:
      return;
    default:
      break;
  }
  inc(counters_.timeouts);
  if (lost_) {
    if (inflight_) drop_head(true);
    after_exchange(now_us);
    return;
  }
  switch (step_) {
    case Step::kJoin: fail(LinkReason::kJoinTimeout, Step::kJoin, now_us); return;
    case Step::kOpen:
      fail(LinkReason::kTimeout, ++open_failures_ >= kOpenFailuresBeforeJoin ? Step::kJoin : Step::kOpen, now_us);
      return;
    default: fail(LinkReason::kTimeout, Step::kAt, now_us); return;
  }
}

// OK (ok = true) or ERROR / FAIL, the final answer to the command in flight.
void EspAt::on_final(bool ok, std::uint64_t now_us) {
  if (step_ == Step::kIdle || step_ == Step::kWait) return;  // late: its command timed out
  if (!ok) inc(counters_.errors);
  if (lost_ && (step_ == Step::kOpen || (!ok && inflight_))) {
    if (inflight_) drop_head(true);
    after_exchange(now_us);
    return;
  }
  switch (step_) {
    case Step::kReset:
      if (!ok) start(Step::kAt, now_us);  // no soft reset: probe what is there
      return;                             // OK: now wait for "ready"
    case Step::kAt:
      if (!ok) return fail(LinkReason::kError, Step::kAt, now_us);
      probe_failures_ = 0;
      return start(Step::kEchoOff, now_us);
    case Step::kEchoOff:
      if (!ok) return fail(LinkReason::kError, Step::kAt, now_us);
      return start(Step::kStationMode, now_us);
    case Step::kStationMode:
      if (!ok) return fail(LinkReason::kError, Step::kAt, now_us);
      return start(Step::kSingleConn, now_us);
    case Step::kSingleConn:
      // ESP-AT refuses to change CIPMUX while a connection is open: then it is ours, opened
      // with CIPMUX=0 before, so the ERROR does not stop the sequence.
      return start(Step::kJoin, now_us);
    case Step::kJoin: {
      if (ok) {
        open_failures_ = 0;
        return start(Step::kOpen, now_us);
      }
      inc(counters_.join_failures);
      static constexpr LinkReason kByCode[] = {LinkReason::kJoinFailed, LinkReason::kJoinTimeout,
                                               LinkReason::kJoinPassword, LinkReason::kJoinNoAp,
                                               LinkReason::kJoinFailed};
      return fail(kByCode[join_code_ < 5 ? join_code_ : 0], Step::kJoin, now_us);
    }
    case Step::kOpen:
      if (ok || already_connected_) {
        failures_ = 0;
        step_ = Step::kIdle;
        return enter(LinkState::kReady, now_us);
      }
      return fail(LinkReason::kError, ++open_failures_ >= kOpenFailuresBeforeJoin ? Step::kJoin : Step::kOpen, now_us);
    case Step::kSendLength:
      if (ok) {
        step_ = Step::kSendPrompt;
        deadline_us_ = now_us + config_.prompt_timeout_us;
        return;
      }
      return fail(LinkReason::kSendFailed, Step::kOpen, now_us);  // no connection? re-open
    case Step::kSendPrompt:
    case Step::kSendData:
      if (!ok) return fail(LinkReason::kSendFailed, Step::kOpen, now_us);
      return;  // a stray OK: keep waiting for the prompt / SEND OK
    case Step::kIdle:
    case Step::kWait:
      return;
  }
}

// ---------------------------------------------------------------------------------------------
// Input

void EspAt::on_line(const char* line, std::size_t n, std::uint64_t now_us) {
  while (n > 0 && (line[n - 1] == '\r' || line[n - 1] == ' ')) --n;
  while (n > 0 && line[0] == ' ') {
    ++line;
    --n;
  }
  if (n == 0) return;
  if (equals(line, n, "OK")) return on_final(true, now_us);
  if (equals(line, n, "ERROR") || equals(line, n, "FAIL")) return on_final(false, now_us);
  if (equals(line, n, "SEND OK") || equals(line, n, "SEND FAIL")) {
    if (step_ != Step::kSendData) return;  // late, after a timeout
    const bool sent = line[5] == 'O';
    drop_head(!sent);
    if (sent) {
      inc(counters_.tx_sent);
    } else {
      reason_ = LinkReason::kSendFailed;
    }
    busy_streak_ = 0;
    return after_exchange(now_us);
  }
  if (equals(line, n, "ready")) {
    if (step_ == Step::kReset) return start(Step::kAt, now_us);
    // Unasked: the module rebooted (brown-out, crash, watchdog). Everything it knew is gone.
    inc(counters_.reboots);
    reason_ = LinkReason::kModuleReboot;
    lost_ = false;
    ipd_left_ = 0;
    return start(Step::kAt, now_us);
  }
  if (equals(line, n, "WIFI DISCONNECT")) {
    if (step_ == Step::kJoin) return;  // AT+CWJAP drops an old association first
    inc(counters_.disconnects);
    if (state_ == LinkState::kReady || state_ == LinkState::kOpening ||
        (state_ == LinkState::kBackoff && after_wait_ != Step::kAt && after_wait_ != Step::kReset))
      link_lost(LinkReason::kWifiDisconnect, Step::kJoin, now_us);
    return;
  }
  if (equals(line, n, "CLOSED")) {
    if (state_ == LinkState::kReady) link_lost(LinkReason::kClosed, Step::kOpen, now_us);
    return;
  }
  if (equals(line, n, "ALREADY CONNECTED")) {
    already_connected_ = step_ == Step::kOpen;
    return;
  }
  if (starts_with(line, n, "+CWJAP:")) {
    join_code_ = static_cast<std::uint8_t>(n > 7 && line[7] >= '0' && line[7] <= '9' ? line[7] - '0' : 0);
    return;
  }
  if (starts_with(line, n, "busy ")) {
    // The module was still working and discarded our command: repeat it a little later.
    inc(counters_.busy);
    if (step_ == Step::kSendData || step_ == Step::kIdle || step_ == Step::kWait) return;
    Step again = step_ == Step::kSendPrompt ? Step::kSendLength : step_;
    busy_step_ = again;
    if (++busy_streak_ > kMaxBusyStreak) return fail(LinkReason::kBusy, Step::kAt, now_us);
    return wait(again, config_.busy_retry_us, now_us);
  }
  if (starts_with(line, n, "+IPD")) {
    inc(counters_.rx_malformed);  // a +IPD header that ended without ':'
    return;
  }
  // Anything else is information we do not need: WIFI CONNECTED, WIFI GOT IP, CONNECT,
  // Recv <n> bytes, ERR CODE:..., an echo before ATE0, the boot banner after a reset.
}

void EspAt::begin_ipd() {
  // "+IPD,<len>" (CIPMUX=0), or "+IPD,<len>,<ip>,<port>" with AT+CIPDINFO=1: the length first.
  std::size_t len = 0;
  std::size_t i = 5;
  bool digits = false;
  while (i < line_len_ && line_[i] >= '0' && line_[i] <= '9' && len <= kMaxIpdBytes) {
    len = len * 10 + static_cast<std::size_t>(line_[i++] - '0');
    digits = true;
  }
  line_len_ = 0;
  if (!digits || len == 0 || len > kMaxIpdBytes) {
    inc(counters_.rx_malformed);
    return;  // unknown length: resynchronise on the next line
  }
  ipd_left_ = len;
  ipd_keep_ = false;
  if (len > kEspMaxDatagramBytes) {
    inc(counters_.rx_oversize);
  } else if (rx_count_ == kEspRxQueueDatagrams) {
    inc(counters_.rx_dropped);
  } else {
    ipd_slot_ = &rx_[(rx_head_ + rx_count_) % kEspRxQueueDatagrams];
    ipd_slot_->len = 0;
    ipd_keep_ = true;
  }
}

void EspAt::feed(std::uint8_t b, std::uint64_t now_us) {
  if (ipd_left_ > 0) {
    if (ipd_keep_) ipd_slot_->bytes[ipd_slot_->len++] = b;
    if (--ipd_left_ == 0 && ipd_keep_) {
      ++rx_count_;
      inc(counters_.rx_datagrams);
    }
    return;
  }
  if (b == '\n') {
    const bool garbled = line_overflow_;
    const std::size_t n = line_len_;
    line_len_ = 0;
    line_overflow_ = false;
    if (garbled) {
      inc(counters_.garbled_lines);
      return;
    }
    return on_line(line_, n, now_us);
  }
  if (line_len_ == 0 && b == '>' && step_ == Step::kSendPrompt) {
    step_ = Step::kSendData;
    out_ = tx_[tx_head_].bytes;
    out_len_ = tx_[tx_head_].len;
    deadline_us_ = now_us + config_.send_timeout_us;
    return;
  }
  if (b == ':' && !line_overflow_ && starts_with(line_, line_len_, "+IPD,")) return begin_ipd();
  if (line_len_ < sizeof line_) {
    line_[line_len_++] = static_cast<char>(b);
  } else {
    line_overflow_ = true;
  }
}

// ---------------------------------------------------------------------------------------------
// The caller's side

void EspAt::poll(std::uint64_t now_us) {
  if (stream_ == nullptr) return;
  last_poll_us_ = now_us;
  std::uint8_t buf[256];
  for (std::size_t total = 0; total < kPollReadBytes;) {
    const std::size_t n = stream_->read(MutableByteSpan(buf, sizeof buf));
    if (n == 0) break;
    for (std::size_t i = 0; i < n; ++i) feed(buf[i], now_us);
    total += n;
  }
  if (step_ != Step::kIdle && now_us >= deadline_us_) on_timeout(now_us);
  if (step_ == Step::kIdle && state_ == LinkState::kReady) {
    while (tx_count_ > 0 && now_us - tx_[tx_head_].queued_us > config_.max_age_us) {
      drop_head(false);
      inc(counters_.tx_expired);
    }
    if (tx_count_ > 0) start(Step::kSendLength, now_us);
  }
  pump();
}

Status EspAt::send(ByteSpan message) {
  if (message.empty() || message.size() > kEspMaxDatagramBytes)
    return Status(StatusCode::kInvalidArgument, "esp_at: datagram empty or longer than 1472 bytes");
  if (!ready()) {
    inc(counters_.tx_refused_down);
    return Status(StatusCode::kUnavailable, "esp_at: link not ready");
  }
  if (tx_count_ == kEspTxQueueDatagrams) {
    inc(counters_.tx_queue_full);
    return Status(StatusCode::kResourceExhausted, "esp_at: transmit queue full");
  }
  Datagram& d = tx_[(tx_head_ + tx_count_) % kEspTxQueueDatagrams];
  std::memcpy(d.bytes, message.data(), message.size());
  d.len = static_cast<std::uint16_t>(message.size());
  d.queued_us = last_poll_us_;
  ++tx_count_;
  return Status::ok();
}

Status EspAt::receive(MutableByteSpan buf, std::size_t* len) {
  if (len == nullptr) return Status(StatusCode::kInvalidArgument, "esp_at: len is null");
  *len = 0;
  if (rx_count_ == 0) return Status(StatusCode::kUnavailable, "esp_at: no datagram waiting");
  const Datagram& d = rx_[rx_head_];
  rx_head_ = (rx_head_ + 1) % kEspRxQueueDatagrams;
  --rx_count_;
  *len = d.len;
  if (d.len > buf.size()) return Status(StatusCode::kResourceExhausted, "esp_at: datagram longer than the buffer, dropped");
  std::memcpy(buf.data(), d.bytes, d.len);
  return Status::ok();
}

LinkStatus EspAt::status() const {
  LinkStatus s;
  s.state = state_;
  s.reason = reason_;
  s.ready = ready();
  s.state_since_us = state_since_us_;
  s.counters = counters_;
  return s;
}

}  // namespace lxg
