// lxguard listen: the train side. Verifies alert messages from one node and prints them as JSON
// Lines; every rejected datagram gets its own line naming the reason; silence is an alarm.
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lxguard/link/message.h"
#include "tools/lib/alert_json.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/ipv4_addr.h"
#include "tools/lib/udp_recv.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

// Every line is flushed at once: a train-side consumer (or a test) reads them as they happen.
void emit(const nlohmann::ordered_json& j) {
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}
void emit(const std::string& line) {
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

int fail(const std::string& why) {
  std::fprintf(stderr, "lxguard listen: %s\n", why.c_str());
  return 2;
}

nlohmann::ordered_json counters_json(const ReceiverCounters& c, std::uint64_t datagrams) {
  nlohmann::ordered_json rejected = nlohmann::ordered_json::object();
  for (std::size_t i = 1; i < kRejectKinds; ++i)
    rejected[reject_name(static_cast<Reject>(i))] = c.rejected[i];
  return {{"event", "counters"},       {"datagrams", datagrams},
          {"accepted", c.accepted},    {"rejected_total", c.rejected_total()},
          {"rejected", rejected},      {"sequence_gaps", c.sequence_gaps},
          {"node_restarts", c.node_restarts}, {"silences", c.silences}};
}

}  // namespace

int cmd_listen(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--udp PORT --key K [--bind ADDR] [--node N] [--count N] [--timeout-ms T]",
      "The train side: receives alert datagrams, verifies each (HMAC-SHA256 under key file K,\n"
      "sequence, freshness, node, framing) and prints JSON Lines on stdout:\n"
      "  {\"event\":\"listening\",...}  once, with the bound address and port\n"
      "  {\"event\":\"alert\",...}      each valid message\n"
      "  {\"event\":\"reject\",\"reason\":\"bad_mac\",...}  each refused datagram\n"
      "  {\"event\":\"silence\",\"alarm\":true,...}  no valid message within --silence-ms: an alarm\n"
      "  {\"event\":\"resumed\",...}    the first valid message after a silence\n"
      "  {\"event\":\"counters\",...}   on exit (after --count datagrams, --timeout-ms, or a signal)",
      {{"udp", "PORT", "UDP port to listen on (0: any free port, see the listening line)"},
       {"key", "K", "the node's key file (32+ raw bytes, or 64+ hex digits)"},
       {"bind", "ADDR", "local IPv4 address to bind (default 127.0.0.1; 0.0.0.0 for all)"},
       {"node", "N", "accept only node N (default: the first node that authenticates)"},
       {"count", "N", "exit after N datagrams, valid or not"},
       {"timeout-ms", "T", "exit after T milliseconds"},
       {"silence-ms", "S", "silence alarm after S ms without a valid message (default 1000)"},
       {"freshness-ms", "F", "reject messages delayed by more than F ms (default 500)"}},
      &code);
  if (!args) return code;
  if (!args->positional().empty()) return fail("unexpected argument '" + args->positional()[0] + "'");
  if (!args->has("udp")) return fail("--udp PORT is required");
  if (!args->has("key")) return fail("--key K is required");

  std::string error;
  const auto port = args->get_int("udp", 0, 0, 65535, &error);
  const auto node = args->get_int("node", 0, 0, 4294967295LL, &error);
  const auto count = args->get_int("count", 0, 1, INT64_MAX, &error);
  const auto timeout_ms = args->get_int("timeout-ms", 0, 1, INT64_MAX / 1000, &error);
  const auto silence_ms = args->get_int("silence-ms", kDefaultSilenceUs / 1000, 1, 86400000, &error);
  const auto freshness_ms = args->get_int("freshness-ms", kDefaultFreshnessUs / 1000, 1, 86400000, &error);
  if (!port || !node || !count || !timeout_ms || !silence_ms || !freshness_ms) return fail(error);
  std::uint32_t bind_ip = 0;
  const std::string bind_text = args->get("bind", "127.0.0.1");
  if (!tools::parse_ipv4(bind_text, &bind_ip)) return fail("--bind: expected an IPv4 address, got '" + bind_text + "'");

  std::vector<std::uint8_t> key;
  if (!tools::read_key_file(args->get("key"), &key, &error)) return fail(error);

  tools::UdpReceiver udp;
  if (!udp.bind({bind_ip, static_cast<std::uint16_t>(*port)}, &error)) return fail(error);

  ReceiverSettings settings;
  settings.expected_node = static_cast<std::uint32_t>(*node);
  settings.silence_us = static_cast<std::uint64_t>(*silence_ms) * 1000;
  settings.freshness_us = static_cast<std::uint64_t>(*freshness_ms) * 1000;
  const std::uint64_t start_us = monotonic_us();
  Receiver receiver;
  const Status st = receiver.init(settings, ByteSpan(key.data(), key.size()), start_us);
  std::fill(key.begin(), key.end(), 0);
  if (!st.is_ok()) return fail(st.reason());

  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: poll returns, the loop ends, counters print
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  emit(nlohmann::ordered_json{{"event", "listening"},
                              {"address", tools::format_ipv4(udp.address().ip)},
                              {"port", udp.port()},
                              {"node", settings.expected_node},
                              {"silence_ms", *silence_ms},
                              {"freshness_ms", *freshness_ms}});

  const bool has_deadline = args->has("timeout-ms");
  const std::uint64_t deadline_us = start_us + static_cast<std::uint64_t>(*timeout_ms) * 1000;
  const std::uint64_t max_datagrams = args->has("count") ? static_cast<std::uint64_t>(*count) : 0;
  std::uint64_t datagrams = 0;
  bool silent = false;
  std::vector<std::uint8_t> buf;
  Alert alert;
  int status = 0;
  while (!g_stop) {
    std::uint64_t now = monotonic_us();
    if (has_deadline && now >= deadline_us) break;
    const std::uint32_t spells = receiver.counters().silences;
    if (receiver.check_silence(now) && receiver.counters().silences != spells) {
      silent = true;
      emit(nlohmann::ordered_json{{"event", "silence"},
                                  {"alarm", true},
                                  {"silent_ms", receiver.silent_for_us(now) / 1000},
                                  {"reason", "no valid message within " + std::to_string(*silence_ms) + " ms"}});
    }
    // Sleep until a datagram, the deadline, or the moment silence would begin.
    std::uint64_t wait_us = UINT64_MAX;
    if (has_deadline) wait_us = deadline_us - now;
    if (!silent) {
      const std::uint64_t quiet = receiver.silent_for_us(now);
      const std::uint64_t until_silence = settings.silence_us >= quiet ? settings.silence_us - quiet + 1 : 1;
      wait_us = std::min(wait_us, until_silence);
    }
    const int wait_ms = wait_us == UINT64_MAX ? -1 : static_cast<int>(std::min<std::uint64_t>((wait_us + 999) / 1000, 60000));
    tools::Ipv4Endpoint from;
    const auto got = udp.receive(&buf, wait_ms, &from, &error);
    if (got == tools::UdpReceiver::Wait::kError) {
      std::fprintf(stderr, "lxguard listen: %s\n", error.c_str());
      status = 1;
      break;
    }
    if (got != tools::UdpReceiver::Wait::kDatagram) continue;
    ++datagrams;
    now = monotonic_us();
    const Reject why = receiver.accept(ByteSpan(buf.data(), buf.size()), now, &alert);
    if (why == Reject::kNone) {
      if (silent) emit(nlohmann::ordered_json{{"event", "resumed"}, {"from", tools::format_endpoint(from)}});
      silent = false;
      emit(tools::alert_to_json(alert));
    } else {
      emit(nlohmann::ordered_json{{"event", "reject"},
                                  {"reason", reject_name(why)},
                                  {"detail", reject_reason(why)},
                                  {"bytes", buf.size()},
                                  {"from", tools::format_endpoint(from)}});
    }
    if (max_datagrams != 0 && datagrams >= max_datagrams) break;
  }
  emit(counters_json(receiver.counters(), datagrams));
  return status;
}

}  // namespace lxg::cli
