// The node's ESP-AT driver (src/link/esp_at.cpp) against the module simulator of `lxguard
// esp-sim` (tools/lib/esp_sim.cpp), in one process with simulated time: every fault the
// simulator injects, with the properties the train side needs: the link says the truth, alerts
// resume after each fault within the driver's backoff bound, and no alert arrives later than the
// receiver's freshness window. Also the simulator's own parsing of its --faults option.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "lxguard/link/esp_at.h"
#include "tests/host/cli_helpers.h"
#include "tools/lib/esp_sim.h"

using lxg::tools::EspFault;
using lxg::tools::EspSim;

namespace {

class SimStream : public lxg::ByteStream {
 public:
  SimStream(EspSim* sim, const std::uint64_t* now_ms) : sim_(sim), now_ms_(now_ms) {}
  std::size_t read(lxg::MutableByteSpan buf) override {
    pending_ += sim_->take_serial(*now_ms_);
    const std::size_t n = std::min(buf.size(), pending_.size());
    std::memcpy(buf.data(), pending_.data(), n);
    pending_.erase(0, n);
    return n;
  }
  std::size_t write(lxg::ByteSpan data) override {
    sim_->from_node(data.data(), data.size(), *now_ms_);
    return data.size();
  }

 private:
  EspSim* sim_;
  const std::uint64_t* now_ms_;
  std::string pending_;
};

struct Run {
  std::vector<std::uint64_t> delivered_ms;  // when each forwarded datagram left the simulator
  std::vector<std::uint64_t> delay_ms;      // its age then (made -> forwarded)
  std::uint32_t made = 0, refused = 0;
  std::uint64_t first_ready_ms = 0;
  bool ever_down_after_up = false;
  lxg::LinkStatus status;
  std::vector<std::string> received;  // datagrams the node got from the train side
};

// 20 "alerts" a second for `total_ms`, each carrying its creation time; the train side's
// datagrams (`to_node`, at their times) go in through the simulator.
Run run(lxg::tools::EspSimOptions opt, std::uint64_t total_ms,
        std::vector<std::pair<std::uint64_t, std::string>> to_node = {}) {
  EspSim sim(std::move(opt));
  std::uint64_t now_ms = 0;
  SimStream stream(&sim, &now_ms);
  lxg::EspAt esp;
  lxg::EspAtConfig c;
  std::strcpy(c.ssid, "lxguard-test");
  std::strcpy(c.passphrase, "level-crossing");
  c.train_ip = 0x7F000001u;
  Run r;
  REQUIRE(esp.init(c, &stream, 0).is_ok());
  for (; now_ms < total_ms; ++now_ms) {
    sim.tick(now_ms);
    esp.poll(now_ms * 1000);
    if (esp.ready() && r.first_ready_ms == 0) r.first_ready_ms = now_ms;
    if (!esp.ready() && r.first_ready_ms != 0) r.ever_down_after_up = true;
    if (now_ms % 50 == 0) {
      ++r.made;
      const std::string msg = "alert@" + std::to_string(now_ms);
      if (!esp.send(lxg::ByteSpan(reinterpret_cast<const std::uint8_t*>(msg.data()), msg.size())).is_ok()) ++r.refused;
    }
    for (const auto& d : sim.take_datagrams()) {
      const std::string s(d.begin(), d.end());
      r.delivered_ms.push_back(now_ms);
      r.delay_ms.push_back(now_ms - std::stoull(s.substr(6)));
    }
    for (const auto& [at, text] : to_node)
      if (at == now_ms) sim.from_train(std::vector<std::uint8_t>(text.begin(), text.end()), now_ms);
    std::uint8_t buf[lxg::kEspMaxDatagramBytes];
    std::size_t len = 0;
    if (esp.receive(lxg::MutableByteSpan(buf, sizeof buf), &len).is_ok()) r.received.emplace_back(reinterpret_cast<char*>(buf), len);
  }
  r.status = esp.status();
  return r;
}

// First delivery at or after `t_ms`, or UINT64_MAX.
std::uint64_t first_after(const Run& r, std::uint64_t t_ms) {
  for (std::uint64_t d : r.delivered_ms)
    if (d >= t_ms) return d;
  return UINT64_MAX;
}
std::size_t delivered_between(const Run& r, std::uint64_t a_ms, std::uint64_t b_ms) {
  std::size_t n = 0;
  for (std::uint64_t d : r.delivered_ms) n += d >= a_ms && d < b_ms;
  return n;
}

}  // namespace

TEST_CASE("esp-sim: --faults parsing", "[esp_sim]") {
  std::vector<lxg::tools::EspFaultSpec> f;
  std::string error;
  REQUIRE(lxg::tools::parse_esp_faults("disconnect@3000+2000,prompt@10+0", &f, &error));
  REQUIRE(f.size() == 2);
  CHECK(f[0].kind == EspFault::kDisconnect);
  CHECK(f[0].start_ms == 3000);
  CHECK(f[0].duration_ms == 2000);
  CHECK(f[1].kind == EspFault::kPrompt);
  REQUIRE(lxg::tools::parse_esp_faults("", &f, &error));
  CHECK(f.empty());
  for (const char* badspec : {"nap@1+2", "error@1", "error+2", "error@x+2", "error@1+2,", "error@1+2z"}) {
    CHECK_FALSE(lxg::tools::parse_esp_faults(badspec, &f, &error));
    CHECK(error.find("fault '") == 0);
  }
}

TEST_CASE("esp-sim: the driver joins, opens and delivers every alert in time", "[esp_sim]") {
  const Run r = run({}, 5000, {{3000, "train hello"}, {3001, std::string("bin\r\n\0\xff", 7)}});
  CHECK(r.first_ready_ms > 0);
  CHECK(r.first_ready_ms < 1500);
  CHECK_FALSE(r.ever_down_after_up);
  CHECK(r.status.counters.tx_failed == 0);
  CHECK(r.delivered_ms.size() == r.made - r.refused);
  for (std::uint64_t d : r.delay_ms) CHECK(d < 100);
  REQUIRE(r.received.size() == 2);
  CHECK(r.received[0] == "train hello");
  CHECK(r.received[1] == std::string("bin\r\n\0\xff", 7));
}

TEST_CASE("esp-sim: each fault: the link tells the truth, alerts resume, none arrives stale", "[esp_sim]") {
  struct Case {
    EspFault kind;
    bool outage;  // the link goes down (alerts stop) while the fault lasts
  };
  const Case c = GENERATE(Case{EspFault::kDisconnect, true}, Case{EspFault::kError, true}, Case{EspFault::kReboot, true},
                          Case{EspFault::kSlow, false}, Case{EspFault::kPrompt, false});
  INFO("fault " << lxg::tools::esp_fault_name(c.kind));
  lxg::tools::EspSimOptions opt;
  opt.faults = {{c.kind, 1000, 2500}};
  const Run r = run(opt, 8000);
  REQUIRE(r.first_ready_ms > 0);
  const std::uint64_t start = r.first_ready_ms + 1000, end = start + 2500;
  // Recovery within the driver's bound: its longest backoff (1 s) plus a join (300 ms) and an
  // open, with margin; a reboot's end is the module's "ready", then probe, join, open.
  const std::uint64_t back = first_after(r, end);
  CHECK(back != UINT64_MAX);
  CHECK(back - end < 1800);
  if (c.outage) {
    CHECK(r.ever_down_after_up);
    CHECK(delivered_between(r, start + 100, end) == 0);
    CHECK(r.status.counters.tx_refused_down > 0);
  } else {
    CHECK(delivered_between(r, start, end) > 0);  // slower, but alerts keep going
  }
  // The train rejects alerts older than 500 ms; the driver discards them before sending instead.
  for (std::uint64_t d : r.delay_ms) CHECK(d < 450);
  CHECK(r.status.state == lxg::LinkState::kReady);
  if (c.kind == EspFault::kReboot) CHECK(r.status.counters.reboots == 1);
  if (c.kind == EspFault::kDisconnect) CHECK(r.status.counters.disconnects == 1);
  if (c.kind == EspFault::kPrompt) CHECK(r.status.counters.prompts_lost > 0);
}

TEST_CASE("esp-sim: a wrong passphrase never reports ready, and says why", "[esp_sim]") {
  lxg::tools::EspSimOptions opt;
  opt.passphrase = "not-it";
  const Run r = run(opt, 6000);
  CHECK(r.first_ready_ms == 0);
  CHECK(r.delivered_ms.empty());
  CHECK(r.refused == r.made);
  CHECK(r.status.reason == lxg::LinkReason::kJoinPassword);
  CHECK(r.status.counters.join_failures >= 4);  // retried, with a backoff of at most 1 s
}

TEST_CASE("esp-sim: the command refuses bad input with a one-line reason", "[esp_sim]") {
  using lxg::test::kLxguard;
  using lxg::test::run;
  const auto help = run(kLxguard + " esp-sim --help");
  CHECK(help.status == 0);
  CHECK(help.out.find("--faults") != std::string::npos);
  const auto none = run(kLxguard + " esp-sim");
  CHECK(none.status == 2);
  CHECK(none.out.find("--serial is required") != std::string::npos);
  const auto serial = run(kLxguard + " esp-sim --serial pty:x --train 127.0.0.1:9");
  CHECK(serial.status == 2);
  CHECK(serial.out.find("--serial: expected tcp:HOST:PORT or listen:HOST:PORT") != std::string::npos);
  const auto faults = run(kLxguard + " esp-sim --serial listen:127.0.0.1:0 --train 127.0.0.1:9 --faults nap@1+2");
  CHECK(faults.status == 2);
  CHECK(faults.out.find("fault 'nap@1+2'") != std::string::npos);
  const auto train = run(kLxguard + " esp-sim --serial listen:127.0.0.1:0 --train nowhere");
  CHECK(train.status == 2);
  CHECK(train.out.find("--train") != std::string::npos);
  // Nothing connects: it gives up after --connect-ms, saying so.
  const auto alone = run(kLxguard + " esp-sim --serial tcp:127.0.0.1:1 --train 127.0.0.1:9 --connect-ms 200");
  CHECK(alone.status == 2);
  CHECK(alone.out.find("nothing accepted a connection") != std::string::npos);
}
