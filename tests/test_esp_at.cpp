// The ESP-AT driver against a scripted fake module: each test lists the transactions it
// expects (what the driver writes, what the module answers) and ends with an "all consumed"
// check, so an extra, missing or reordered command fails. Time is the test's: nothing sleeps.
#include <catch2/catch.hpp>

#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "lxguard/link/esp_at.h"

using lxg::EspAt;
using lxg::EspAtConfig;
using lxg::LinkReason;
using lxg::LinkState;
using lxg::StatusCode;

namespace {

// The module's side of the UART. Bytes the driver writes are matched against the script in
// order; a match queues that transaction's answer for the driver to read.
class FakeModule : public lxg::ByteStream {
 public:
  void expect(std::string command, std::string reply = "") { script_.push_back({std::move(command), std::move(reply)}); }
  void say(const std::string& bytes) { to_driver_ += bytes; }  // unsolicited
  // The UART takes at most `bytes` per refill() (the rig refills once per simulated ms).
  void set_write_room(std::size_t bytes) { room_ = budget_ = bytes; }
  void refill() { budget_ = room_; }

  std::size_t read(lxg::MutableByteSpan buf) override {
    const std::size_t n = std::min(buf.size(), to_driver_.size());
    std::memcpy(buf.data(), to_driver_.data(), n);
    to_driver_.erase(0, n);
    return n;
  }
  std::size_t write(lxg::ByteSpan data) override {
    const std::size_t n = std::min(budget_, data.size());
    budget_ -= n;
    written_.append(reinterpret_cast<const char*>(data.data()), n);
    while (!script_.empty() && written_.size() >= script_.front().command.size()) {
      const std::string& want = script_.front().command;
      if (written_.compare(0, want.size(), want) != 0) {
        mismatches_.push_back("expected '" + printable(want) + "', got '" + printable(written_) + "'");
        written_.clear();
        script_.clear();
        break;
      }
      written_.erase(0, want.size());
      to_driver_ += script_.front().reply;
      script_.pop_front();
    }
    return n;
  }

  // Every expected transaction happened, nothing unexpected was written, no answer unread.
  bool all_consumed() const { return script_.empty() && written_.empty() && mismatches_.empty() && to_driver_.empty(); }
  std::string report() const {
    std::string r;
    for (const auto& m : mismatches_) r += m + "\n";
    if (!script_.empty()) r += "still expected: '" + printable(script_.front().command) + "'\n";
    if (!written_.empty()) r += "unexpected: '" + printable(written_) + "'\n";
    if (!to_driver_.empty()) r += "unread: '" + printable(to_driver_) + "'\n";
    return r;
  }
  std::size_t pending() const { return script_.size(); }

 private:
  static std::string printable(const std::string& s) {
    std::string r;
    for (char c : s) r += c == '\r' ? std::string("\\r") : c == '\n' ? std::string("\\n") : std::string(1, c);
    return r;
  }
  struct Transaction {
    std::string command, reply;
  };
  std::deque<Transaction> script_;
  std::string written_, to_driver_;
  std::vector<std::string> mismatches_;
  std::size_t room_ = SIZE_MAX, budget_ = SIZE_MAX;
};

EspAtConfig config() {
  EspAtConfig c;
  std::strcpy(c.ssid, "lx,guard\"1");
  std::strcpy(c.passphrase, "pass\\word");
  c.train_ip = 0x7F000001u;
  c.train_port = 47800;
  c.local_port = 47801;
  return c;
}

const std::string kOk = "\r\nOK\r\n";
const std::string kJoin = "AT+CWJAP=\"lx\\,guard\\\"1\",\"pass\\\\word\"\r\n";
const std::string kOpen = "AT+CIPSTART=\"UDP\",\"127.0.0.1\",47800,47801,0\r\n";

void expect_probe(FakeModule& m) {
  m.expect("AT\r\n", "AT\r\r\n" + kOk);  // echo still on
  m.expect("ATE0\r\n", "ATE0\r\r\n" + kOk);
  m.expect("AT+CWMODE=1\r\n", kOk);
  m.expect("AT+CIPMUX=0\r\n", kOk);
}
void expect_join_open(FakeModule& m) {
  m.expect(kJoin, "WIFI CONNECTED\r\nWIFI GOT IP\r\n" + kOk);
  m.expect(kOpen, "CONNECT\r\n" + kOk);
}
void expect_bringup(FakeModule& m) {
  m.expect("AT+RST\r\n", kOk + "\r\nets Jun  8 2016 00:22:57\r\n\x01\xfe garbage\r\nready\r\n");
  expect_probe(m);
  expect_join_open(m);
}
std::string send_ok(std::size_t n) { return "\r\nRecv " + std::to_string(n) + " bytes\r\n\r\nSEND OK\r\n"; }
void expect_send(FakeModule& m, const std::string& payload) {
  m.expect("AT+CIPSEND=" + std::to_string(payload.size()) + "\r\n", kOk + "> ");
  m.expect(payload, send_ok(payload.size()));
}

lxg::ByteSpan bytes(const std::string& s) { return lxg::ByteSpan(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); }

struct Rig {
  FakeModule m;
  EspAt esp;
  std::uint64_t now_us = 1000;

  void init() { REQUIRE(esp.init(config(), &m, now_us).is_ok()); }
  void run_ms(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) {
      m.refill();
      esp.poll(now_us);
      now_us += 1000;
    }
  }
  // Polls until ready (true) or max_ms of simulated time passed (false).
  bool run_until_ready(std::uint32_t max_ms = 30000) {
    for (std::uint32_t i = 0; i < max_ms; ++i) {
      esp.poll(now_us);
      if (esp.ready()) return true;
      now_us += 1000;
    }
    return false;
  }
  void up() {
    expect_bringup(m);
    init();
    REQUIRE(run_until_ready());
    REQUIRE(m.all_consumed());
  }
  const lxg::LinkCounters& c() {
    status_ = esp.status();
    return status_.counters;
  }
  lxg::LinkStatus status_;
};

#define CHECK_CONSUMED(rig) \
  do {                      \
    INFO((rig).m.report()); \
    CHECK((rig).m.all_consumed()); \
  } while (0)

}  // namespace

TEST_CASE("esp_at: config validation names the bad field", "[esp_at]") {
  EspAtConfig c = config();
  CHECK(lxg::validate(c).is_ok());
  c.ssid[0] = '\0';
  CHECK(std::strstr(lxg::validate(c).reason(), "ssid") != nullptr);
  c = config();
  std::memset(c.ssid, 'x', sizeof c.ssid);
  CHECK(lxg::validate(c).code() == StatusCode::kInvalidArgument);
  c = config();
  c.train_ip = 0;
  CHECK(std::strstr(lxg::validate(c).reason(), "train_ip") != nullptr);
  c = config();
  c.local_port = 0;
  CHECK(lxg::validate(c).code() == StatusCode::kInvalidArgument);
  c = config();
  c.backoff_min_us = c.backoff_max_us + 1;
  CHECK(std::strstr(lxg::validate(c).reason(), "backoff") != nullptr);
  c = config();
  c.prompt_timeout_us = 0;
  CHECK(lxg::validate(c).code() == StatusCode::kInvalidArgument);
  EspAt esp;
  CHECK(esp.init(config(), nullptr, 0).code() == StatusCode::kInvalidArgument);
  c.prompt_timeout_us = 0;
  FakeModule m;
  CHECK(esp.init(c, &m, 0).code() == StatusCode::kInvalidArgument);
  CHECK(esp.status().state == LinkState::kOff);
  CHECK(m.all_consumed());  // nothing was written
}

TEST_CASE("esp_at: reset, probe, station mode, join with escaped credentials, UDP open", "[esp_at]") {
  Rig r;
  expect_bringup(r.m);
  r.init();
  CHECK(r.esp.status().state == LinkState::kResetting);
  CHECK_FALSE(r.esp.ready());
  CHECK(r.esp.send(bytes("early")).code() == StatusCode::kUnavailable);
  REQUIRE(r.run_until_ready());
  CHECK_CONSUMED(r);
  const auto s = r.esp.status();
  CHECK(s.state == LinkState::kReady);
  CHECK(s.ready);
  CHECK(s.reason == LinkReason::kNone);
  CHECK(s.counters.link_ups == 1);
  CHECK(s.counters.resets == 1);
  CHECK(s.counters.tx_refused_down == 1);
  CHECK(s.counters.errors == 0);
}

TEST_CASE("esp_at: send is length, OK, prompt, data, SEND OK", "[esp_at]") {
  Rig r;
  r.up();
  expect_send(r.m, "hello");
  REQUIRE(r.esp.send(bytes("hello")).is_ok());
  CHECK(r.esp.tx_pending() == 1);
  r.run_ms(10);
  CHECK_CONSUMED(r);
  CHECK(r.esp.tx_pending() == 0);
  CHECK(r.c().tx_sent == 1);

  SECTION("binary payloads with CR, LF and '>' go out untouched, in order") {
    const std::string a("\r\n>OK\r\n\0\xff", 9), b(1472, '\n');
    expect_send(r.m, a);
    expect_send(r.m, b);
    REQUIRE(r.esp.send(bytes(a)).is_ok());
    REQUIRE(r.esp.send(bytes(b)).is_ok());
    r.run_ms(10);
    CHECK_CONSUMED(r);
    CHECK(r.c().tx_sent == 3);
  }
  SECTION("a UART that takes 3 bytes per ms: the exchange spreads over polls, never waits") {
    r.m.set_write_room(3);
    const std::string big(100, 'x');
    expect_send(r.m, big);
    REQUIRE(r.esp.send(bytes(big)).is_ok());
    r.run_ms(1);
    CHECK(r.m.pending() == 2);  // the command is not even out yet
    r.run_ms(100);
    CHECK_CONSUMED(r);
    CHECK(r.c().tx_sent == 2);
  }
  SECTION("bad sizes are refused without a word to the module") {
    CHECK(r.esp.send(lxg::ByteSpan()).code() == StatusCode::kInvalidArgument);
    const std::string too_big(lxg::kEspMaxDatagramBytes + 1, 'x');
    CHECK(r.esp.send(bytes(too_big)).code() == StatusCode::kInvalidArgument);
    r.run_ms(10);
    CHECK_CONSUMED(r);
  }
}

TEST_CASE("esp_at: a flood while the queue is full is counted and never waits", "[esp_at]") {
  Rig r;
  r.up();
  r.m.expect("AT+CIPSEND=2\r\n");  // the module sits on it: nothing drains
  for (int i = 0; i < 4; ++i) REQUIRE(r.esp.send(bytes("a" + std::to_string(i))).is_ok());
  r.run_ms(1);
  for (int i = 0; i < 1000; ++i) CHECK(r.esp.send(bytes("flood")).code() == StatusCode::kResourceExhausted);
  CHECK(r.c().tx_queue_full == 1000);
  CHECK(r.esp.tx_pending() == 4);
  // The module answers at last: the four queued go out in order, the flood was never queued.
  r.m.say(kOk + "> ");
  r.m.expect("a0", send_ok(2));
  expect_send(r.m, "a1");
  expect_send(r.m, "a2");
  expect_send(r.m, "a3");
  r.run_ms(20);
  CHECK_CONSUMED(r);
  CHECK(r.c().tx_sent == 4);
  CHECK(r.c().tx_queue_full == 1000);
}

TEST_CASE("esp_at: datagrams queued behind a slow exchange past max_age are discarded unsent", "[esp_at]") {
  Rig r;
  r.up();
  r.m.expect("AT+CIPSEND=2\r\n");  // the module takes 300 ms to answer
  REQUIRE(r.esp.send(bytes("a0")).is_ok());
  r.run_ms(1);
  REQUIRE(r.esp.send(bytes("a1")).is_ok());
  REQUIRE(r.esp.send(bytes("a2")).is_ok());
  r.run_ms(150);
  REQUIRE(r.esp.send(bytes("a3")).is_ok());  // younger: survives
  r.run_ms(150);
  r.m.say(kOk + "> ");
  r.m.expect("a0", send_ok(2));
  expect_send(r.m, "a3");
  r.run_ms(10);
  CHECK_CONSUMED(r);
  CHECK(r.c().tx_sent == 2);
  CHECK(r.c().tx_expired == 2);
}

TEST_CASE("esp_at: join failures map +CWJAP codes, back off, and re-join", "[esp_at]") {
  Rig r;
  r.m.expect("AT+RST\r\n", kOk + "ready\r\n");
  expect_probe(r.m);
  r.m.expect(kJoin, "+CWJAP:2\r\n\r\nFAIL\r\n");
  r.m.expect(kJoin, "WIFI DISCONNECT\r\n+CWJAP:3\r\n\r\nERROR\r\n");
  r.m.expect(kJoin, "+CWJAP:1\r\n\r\nFAIL\r\n");
  r.init();
  r.run_ms(5);
  CHECK(r.esp.status().reason == LinkReason::kJoinPassword);
  CHECK(r.esp.status().state == LinkState::kBackoff);
  r.run_ms(150);
  CHECK(r.esp.status().reason == LinkReason::kJoinNoAp);
  r.run_ms(250);
  CHECK(r.esp.status().reason == LinkReason::kJoinTimeout);
  expect_join_open(r.m);
  REQUIRE(r.run_until_ready());
  CHECK_CONSUMED(r);
  CHECK(r.c().join_failures == 3);
  CHECK(r.c().disconnects == 0);  // the one inside AT+CWJAP is the join's own
}

TEST_CASE("esp_at: a join that never answers times out and is retried", "[esp_at]") {
  Rig r;
  r.m.expect("AT+RST\r\n", kOk + "ready\r\n");
  expect_probe(r.m);
  r.m.expect(kJoin);
  r.init();
  r.run_ms(19000);
  CHECK(r.esp.status().state == LinkState::kJoining);
  r.run_ms(1002);
  CHECK(r.esp.status().state == LinkState::kBackoff);
  CHECK(r.esp.status().reason == LinkReason::kJoinTimeout);
  CHECK(r.c().timeouts == 1);
  expect_join_open(r.m);
  REQUIRE(r.run_until_ready());
  CHECK_CONSUMED(r);
}

TEST_CASE("esp_at: a silent module is probed, backed off, then reset", "[esp_at]") {
  Rig r;
  r.m.expect("AT+RST\r\n");  // no "ready": probe after the boot timeout
  r.m.expect("AT\r\n");
  r.m.expect("AT\r\n");
  r.m.expect("AT\r\n");
  r.m.expect("AT+RST\r\n", "ready\r\n");
  expect_probe(r.m);
  expect_join_open(r.m);
  r.init();
  REQUIRE(r.run_until_ready(20000));
  CHECK_CONSUMED(r);
  CHECK(r.c().timeouts == 3);
  CHECK(r.c().resets == 2);
}

TEST_CASE("esp_at: ERROR and busy answers", "[esp_at]") {
  Rig r;
  r.up();
  SECTION("ERROR to CIPSEND: the datagram is lost, the connection re-opened, the next one goes") {
    r.m.expect("AT+CIPSEND=3\r\n", "\r\nERROR\r\n");
    r.m.expect(kOpen, "ALREADY CONNECTED\r\n\r\nERROR\r\n");
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(2);
    CHECK_FALSE(r.esp.ready());
    CHECK(r.esp.status().reason == LinkReason::kSendFailed);
    CHECK(r.esp.send(bytes("two")).code() == StatusCode::kUnavailable);
    REQUIRE(r.run_until_ready(1000));
    expect_send(r.m, "three");
    REQUIRE(r.esp.send(bytes("three")).is_ok());
    r.run_ms(5);
    CHECK_CONSUMED(r);
    CHECK(r.c().tx_failed == 1);
    CHECK(r.c().tx_sent == 1);
    CHECK(r.c().errors == 2);
    CHECK(r.c().link_downs == 1);
  }
  SECTION("SEND FAIL: the datagram is lost, the link stays up") {
    r.m.expect("AT+CIPSEND=3\r\n", kOk + ">");
    r.m.expect("one", "\r\nRecv 3 bytes\r\n\r\nSEND FAIL\r\n");
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(3);
    CHECK(r.esp.ready());
    CHECK(r.c().tx_failed == 1);
    CHECK(r.esp.status().reason == LinkReason::kSendFailed);
    CHECK_CONSUMED(r);
  }
  SECTION("busy p...: the command is repeated a little later") {
    r.m.expect("AT+CIPSEND=3\r\n", "busy p...\r\n");
    r.m.expect("AT+CIPSEND=3\r\n", "busy p...\r\n");
    expect_send(r.m, "one");
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(50);
    CHECK(r.m.pending() == 3);  // waiting the busy retry, not hammering
    r.run_ms(300);
    CHECK_CONSUMED(r);
    CHECK(r.c().busy == 2);
    CHECK(r.c().tx_sent == 1);
  }
  SECTION("a module that stays busy is a failure, then probed again") {
    for (int i = 0; i < 11; ++i) r.m.expect("AT+CIPSEND=3\r\n", "busy s...\r\n");
    expect_probe(r.m);
    r.m.expect(kJoin, kOk);
    r.m.expect(kOpen, kOk);
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(1200);
    CHECK(r.esp.status().reason == LinkReason::kBusy);
    REQUIRE(r.run_until_ready(1000));
    CHECK_CONSUMED(r);
    CHECK(r.c().busy == 11);
    CHECK(r.c().tx_failed == 1);
  }
}

TEST_CASE("esp_at: a module reboot drops the link, flushes the queue, and is recovered", "[esp_at]") {
  Rig r;
  r.up();
  r.m.expect("AT+CIPSEND=1\r\n");
  for (const char* p : {"a", "b", "c"}) REQUIRE(r.esp.send(bytes(p)).is_ok());
  r.run_ms(1);
  expect_probe(r.m);
  expect_join_open(r.m);
  r.m.say(std::string("\r\nets Jun  8 2016 00:22:57\r\nrst:0x1 (POWERON_RESET)\r\n\xff\x00\x7f\r\n", 58));
  r.run_ms(1);
  CHECK(r.esp.ready());  // boot noise alone is ignored
  r.m.say("ready\r\n");
  r.run_ms(1);  // the fake answers at once: down and up again within the poll
  CHECK(r.esp.status().reason == LinkReason::kModuleReboot);
  REQUIRE(r.run_until_ready(1000));
  CHECK_CONSUMED(r);
  CHECK(r.c().reboots == 1);
  CHECK(r.c().tx_failed == 1);   // the one in its exchange
  CHECK(r.c().tx_flushed == 2);  // the two behind it
  CHECK(r.c().link_ups == 2);
  CHECK(r.c().link_downs == 1);
}

TEST_CASE("esp_at: WIFI DISCONNECT and CLOSED", "[esp_at]") {
  Rig r;
  r.up();
  SECTION("while idle: re-join at once") {
    r.m.expect(kJoin, "WIFI CONNECTED\r\nWIFI GOT IP\r\n" + kOk);
    r.m.expect(kOpen, "ALREADY CONNECTED\r\n\r\nERROR\r\n");
    r.m.say("WIFI DISCONNECT\r\n");
    r.run_ms(1);  // the fake answers at once: down and up again within the poll
    CHECK(r.esp.ready());
    CHECK(r.esp.status().reason == LinkReason::kWifiDisconnect);
    CHECK_CONSUMED(r);
    CHECK(r.c().disconnects == 1);
    CHECK(r.c().link_downs == 1);
    CHECK(r.c().link_ups == 2);
  }
  SECTION("during a send: the exchange finishes, then re-join; refused while down") {
    r.m.expect("AT+CIPSEND=3\r\n", kOk + "> ");
    r.m.expect("one", "WIFI DISCONNECT\r\n\r\nRecv 3 bytes\r\n\r\nSEND FAIL\r\n");
    r.m.expect(kJoin, "+CWJAP:3\r\n\r\nFAIL\r\n");
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(3);
    CHECK_FALSE(r.esp.ready());
    CHECK(r.esp.send(bytes("two")).code() == StatusCode::kUnavailable);
    r.run_ms(3);
    CHECK(r.esp.status().state == LinkState::kBackoff);
    CHECK(r.esp.status().reason == LinkReason::kJoinNoAp);
    expect_join_open(r.m);
    REQUIRE(r.run_until_ready(1000));
    CHECK_CONSUMED(r);
    CHECK(r.c().tx_failed == 1);
    CHECK(r.c().tx_refused_down == 1);
  }
  SECTION("CLOSED: re-open") {
    r.m.expect(kOpen, "CONNECT\r\n" + kOk);
    r.m.say("CLOSED\r\n");
    r.run_ms(1);
    CHECK(r.esp.status().reason == LinkReason::kClosed);
    REQUIRE(r.run_until_ready(100));
    CHECK_CONSUMED(r);
  }
  SECTION("an open that keeps failing leads back to a join") {
    r.m.expect(kOpen, "\r\nERROR\r\n");
    r.m.expect(kOpen, "\r\nERROR\r\n");
    r.m.expect(kOpen, "\r\nERROR\r\n");
    expect_join_open(r.m);
    r.m.say("CLOSED\r\n");
    REQUIRE(r.run_until_ready(3000));
    CHECK_CONSUMED(r);
  }
}

TEST_CASE("esp_at: a lost prompt, a lost SEND OK", "[esp_at]") {
  Rig r;
  r.up();
  SECTION("no '>': after the prompt timeout the data go anyway, and the module confirms them") {
    r.m.expect("AT+CIPSEND=3\r\n", kOk);
    r.m.expect("one", send_ok(3));
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(100);
    CHECK(r.m.pending() == 1);
    r.run_ms(100);
    CHECK_CONSUMED(r);
    CHECK(r.c().prompts_lost == 1);
    CHECK(r.c().tx_sent == 1);
    CHECK(r.esp.ready());
  }
  SECTION("no '>' and the data read as a bad command: ERROR, re-open") {
    r.m.expect("AT+CIPSEND=3\r\n", kOk);
    r.m.expect("one", "\r\nERROR\r\n");
    r.m.expect(kOpen, "ALREADY CONNECTED\r\n\r\nERROR\r\n");
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(600);
    REQUIRE(r.run_until_ready(1000));
    CHECK_CONSUMED(r);
    CHECK(r.c().prompts_lost == 1);
    CHECK(r.c().tx_failed == 1);
  }
  SECTION("no SEND OK: timeout, the datagram counted lost, the module probed") {
    r.m.expect("AT+CIPSEND=3\r\n", kOk + ">");
    r.m.expect("one");
    expect_probe(r.m);
    r.m.expect(kJoin, kOk);
    r.m.expect(kOpen, kOk);
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(1100);
    CHECK(r.esp.status().reason == LinkReason::kTimeout);
    REQUIRE(r.run_until_ready(1000));
    CHECK_CONSUMED(r);
    CHECK(r.c().tx_failed == 1);
    CHECK(r.c().timeouts == 1);
  }
}

TEST_CASE("esp_at: +IPD datagrams from the train side", "[esp_at]") {
  Rig r;
  r.up();
  std::uint8_t buf[lxg::kEspMaxDatagramBytes];
  std::size_t len = 99;
  CHECK(r.esp.receive(lxg::MutableByteSpan(buf, sizeof buf), &len).code() == StatusCode::kUnavailable);
  CHECK(len == 0);
  CHECK(r.esp.receive(lxg::MutableByteSpan(buf, sizeof buf), nullptr).code() == StatusCode::kInvalidArgument);

  SECTION("binary payloads, with line ends inside, between and within other answers") {
    const std::string p1("ab\r\nOK\r\n", 8), p2("\0\xff+IPD,3:", 9);
    r.m.expect("AT+CIPSEND=3\r\n", "\r\n+IPD,8:" + p1 + kOk + "\r\n+IPD,9,127.0.0.1,47800:" + p2 + "> ");
    r.m.expect("one", send_ok(3));
    REQUIRE(r.esp.send(bytes("one")).is_ok());
    r.run_ms(5);
    CHECK_CONSUMED(r);
    CHECK(r.c().tx_sent == 1);
    REQUIRE(r.esp.receive(lxg::MutableByteSpan(buf, sizeof buf), &len).is_ok());
    CHECK(std::string(reinterpret_cast<char*>(buf), len) == p1);
    REQUIRE(r.esp.receive(lxg::MutableByteSpan(buf, sizeof buf), &len).is_ok());
    CHECK(std::string(reinterpret_cast<char*>(buf), len) == p2);
    CHECK(r.c().rx_datagrams == 2);
  }
  SECTION("a full queue drops (counted), a short buffer drops (told), oversize and garbage skip") {
    for (int i = 0; i < 6; ++i) r.m.say("+IPD,2:" + std::to_string(10 + i));
    r.m.say("+IPD,1473:" + std::string(1473, 'z'));
    r.m.say("+IPD,x:\r\n+IPD,5\r\n");
    r.run_ms(1);
    CHECK(r.c().rx_datagrams == 4);
    CHECK(r.c().rx_dropped == 2);
    CHECK(r.c().rx_oversize == 1);
    CHECK(r.c().rx_malformed == 2);
    CHECK(r.esp.receive(lxg::MutableByteSpan(buf, 1), &len).code() == StatusCode::kResourceExhausted);
    CHECK(len == 2);
    REQUIRE(r.esp.receive(lxg::MutableByteSpan(buf, sizeof buf), &len).is_ok());
    CHECK(std::string(reinterpret_cast<char*>(buf), len) == "11");
    expect_send(r.m, "still");  // the stream is back in step
    REQUIRE(r.esp.send(bytes("still")).is_ok());
    r.run_ms(5);
    CHECK_CONSUMED(r);
  }
}

TEST_CASE("esp_at: a line longer than the buffer is counted, the next answer still parses", "[esp_at]") {
  Rig r;
  r.up();
  r.m.expect("AT+CIPSEND=3\r\n", std::string(500, 'g') + "\r\n" + kOk + ">");
  r.m.expect("one", send_ok(3));
  REQUIRE(r.esp.send(bytes("one")).is_ok());
  r.run_ms(5);
  CHECK_CONSUMED(r);
  CHECK(r.c().garbled_lines == 1);
  CHECK(r.c().tx_sent == 1);
}

TEST_CASE("esp_at: init again restarts from a reset and keeps the counters", "[esp_at]") {
  Rig r;
  r.up();
  expect_bringup(r.m);
  r.init();
  CHECK_FALSE(r.esp.ready());
  REQUIRE(r.run_until_ready());
  CHECK_CONSUMED(r);
  CHECK(r.c().resets == 2);
  CHECK(r.c().link_ups == 2);
}
