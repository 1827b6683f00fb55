// lxguard listen: the train side. Opens a secure session to one node (lxguard/link/session.h:
// a challenge from here, the node's answer, a confirm), verifies the session's alerts and
// prints them as JSON Lines; every rejected datagram gets its own line naming the reason;
// silence (before the session is open, too) is an alarm.
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lxguard/link/message.h"
#include "lxguard/link/session.h"
#include "tools/lib/alert_json.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/ipv4_addr.h"
#include "tools/lib/os_random.h"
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

nlohmann::ordered_json counters_json(const TrainCounters& t, std::uint64_t datagrams) {
  const ReceiverCounters& c = t.receiver;
  nlohmann::ordered_json rejected = nlohmann::ordered_json::object();
  for (std::size_t i = 1; i < kRejectKinds; ++i)
    rejected[reject_name(static_cast<Reject>(i))] = c.rejected[i];
  return {{"event", "counters"},       {"datagrams", datagrams},
          {"accepted", c.accepted},    {"rejected_total", c.rejected_total()},
          {"rejected", rejected},      {"sequence_gaps", c.sequence_gaps},
          {"silences", c.silences},    {"challenges", t.challenges},
          {"sessions", t.sessions},    {"no_session_beats", t.no_session_beats}};
}

std::string hex64(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

int cmd_listen(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--udp PORT --peer HOST:PORT --node N --key K [options]",
      "The train side: opens a secure session to node N at HOST:PORT (a random challenge, the\n"
      "node's answer, a confirm; the session key comes from key file K and both random numbers),\n"
      "renews it every --rekey-ms, verifies every alert of the session (HMAC-SHA256 under the\n"
      "session key, sequence, freshness against this side's clock, node, framing) and prints\n"
      "JSON Lines on stdout:\n"
      "  {\"event\":\"listening\",...}  once, with the bound address and port\n"
      "  {\"event\":\"challenge\",...}  each challenge sent (first tries, retries, renewals)\n"
      "  {\"event\":\"session\",...}    each session opened\n"
      "  {\"event\":\"alert\",...}      each valid message\n"
      "  {\"event\":\"reject\",\"reason\":\"bad_mac\",...}  each refused datagram\n"
      "  {\"event\":\"silence\",\"alarm\":true,...}  no valid message within --silence-ms: an alarm\n"
      "  {\"event\":\"resumed\",...}    the first valid message after a silence\n"
      "  {\"event\":\"counters\",...}   on exit (after --count datagrams, --timeout-ms, or a signal)",
      {{"udp", "PORT", "UDP port to listen on (0: any free port, see the listening line)"},
       {"peer", "HOST:PORT", "the node's session address (lxguard run --send ... --session-port)"},
       {"node", "N", "the node's id (1..)"},
       {"key", "K", "the node's key file (32..64 raw bytes, or 64..128 hex digits)"},
       {"key-id", "I", "the key's id (default 1)"},
       {"next-key", "K2", "a second key file, held during a rotation (sessions alternate)"},
       {"next-key-id", "I2", "its id (default 2)"},
       {"bind", "ADDR", "local IPv4 address to bind (default 127.0.0.1; 0.0.0.0 for all)"},
       {"count", "N", "exit after N datagrams, valid or not"},
       {"timeout-ms", "T", "exit after T milliseconds"},
       {"silence-ms", "S", "silence alarm after S ms without a valid message (default 1000)"},
       {"freshness-ms", "F", "reject messages possibly delayed by more than F ms (default 500)"},
       {"retry-ms", "R", "retry an unanswered challenge after R ms, the longest round trip (default 250)"},
       {"rekey-ms", "K", "renew the session every K ms (default 60000)"}},
      &code);
  if (!args) return code;
  if (!args->positional().empty()) return fail("unexpected argument '" + args->positional()[0] + "'");
  if (!args->has("udp")) return fail("--udp PORT is required");
  if (!args->has("key")) return fail("--key K is required");
  if (!args->has("peer")) return fail("--peer HOST:PORT is required (the node's session address)");
  if (!args->has("node")) return fail("--node N is required (the session names the node)");

  std::string error;
  const auto port = args->get_int("udp", 0, 0, 65535, &error);
  const auto node = args->get_int("node", 0, 1, 4294967295LL, &error);
  const auto key_id = args->get_int("key-id", 1, 0, 65535, &error);
  const auto next_key_id = args->get_int("next-key-id", 2, 0, 65535, &error);
  const auto count = args->get_int("count", 0, 1, INT64_MAX, &error);
  const auto timeout_ms = args->get_int("timeout-ms", 0, 1, INT64_MAX / 1000, &error);
  const auto silence_ms = args->get_int("silence-ms", kDefaultSilenceUs / 1000, 1, 86400000, &error);
  const auto freshness_ms = args->get_int("freshness-ms", kDefaultFreshnessUs / 1000, 2, 86400000, &error);
  const auto retry_ms = args->get_int("retry-ms", kDefaultRetryUs / 1000, 1, 86400000, &error);
  const auto rekey_ms = args->get_int("rekey-ms", kDefaultRekeyUs / 1000, 1, 86400000, &error);
  if (!port || !node || !key_id || !next_key_id || !count || !timeout_ms || !silence_ms || !freshness_ms ||
      !retry_ms || !rekey_ms)
    return fail(error);
  std::uint32_t bind_ip = 0;
  const std::string bind_text = args->get("bind", "127.0.0.1");
  if (!tools::parse_ipv4(bind_text, &bind_ip)) return fail("--bind: expected an IPv4 address, got '" + bind_text + "'");
  tools::Ipv4Endpoint peer;
  if (!tools::parse_endpoint(args->get("peer"), &peer, &error)) return fail("--peer: " + error);

  std::vector<std::uint8_t> key, next_key;
  if (!tools::read_key_file(args->get("key"), &key, &error)) return fail(error);
  if (args->has("next-key") && !tools::read_key_file(args->get("next-key"), &next_key, &error)) return fail(error);
  if (args->has("next-key") && *next_key_id == *key_id) return fail("--next-key-id must differ from --key-id");

  tools::UdpReceiver udp;
  if (!udp.bind({bind_ip, static_cast<std::uint16_t>(*port)}, &error)) return fail(error);

  TrainSettings settings;
  settings.node_id = static_cast<std::uint32_t>(*node);
  settings.silence_us = static_cast<std::uint64_t>(*silence_ms) * 1000;
  settings.freshness_us = static_cast<std::uint64_t>(*freshness_ms) * 1000;
  settings.retry_us = static_cast<std::uint64_t>(*retry_ms) * 1000;
  settings.rekey_us = static_cast<std::uint64_t>(*rekey_ms) * 1000;
  settings.max_session_us = 2 * settings.rekey_us;
  std::uint8_t seed[48];
  if (!tools::os_random(seed, sizeof seed, &error)) return fail(error);
  const std::uint64_t start_us = monotonic_us();
  SessionTrain train;
  Status st = train.init(settings, static_cast<std::uint16_t>(*key_id), ByteSpan(key.data(), key.size()),
                         ByteSpan(seed, sizeof seed), start_us);
  if (st.is_ok() && !next_key.empty())
    st = train.install_key(static_cast<std::uint16_t>(*next_key_id), ByteSpan(next_key.data(), next_key.size()));
  std::fill(key.begin(), key.end(), 0);
  std::fill(next_key.begin(), next_key.end(), 0);
  if (!st.is_ok()) return fail(st.reason());

  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: poll returns, the loop ends, counters print
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  emit(nlohmann::ordered_json{{"event", "listening"},
                              {"address", tools::format_ipv4(udp.address().ip)},
                              {"port", udp.port()},
                              {"peer", tools::format_endpoint(peer)},
                              {"node", settings.node_id},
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
  std::uint8_t frame[kMaxSessionFrameBytes];
  while (!g_stop) {
    std::uint64_t now = monotonic_us();
    if (has_deadline && now >= deadline_us) break;
    const std::uint32_t spells = train.counters().receiver.silences;
    if (train.check_silence(now) && train.counters().receiver.silences != spells) {
      silent = true;
      emit(nlohmann::ordered_json{{"event", "silence"},
                                  {"alarm", true},
                                  {"silent_ms", train.silent_for_us(now) / 1000},
                                  {"in_session", train.in_session()},
                                  {"reason", "no valid message within " + std::to_string(*silence_ms) + " ms"}});
    }
    // The handshake: a challenge, a retry, a renewal or a confirm, when due.
    const std::uint32_t challenges = train.counters().challenges;
    const auto out = train.poll(now, MutableByteSpan(frame, sizeof frame));
    if (!out.is_ok()) {
      std::fprintf(stderr, "lxguard listen: %s\n", out.status().reason());
      status = 1;
      break;
    }
    if (*out > 0) {
      if (!udp.send_to(peer, frame, *out, &error))
        emit(nlohmann::ordered_json{{"event", "send_error"}, {"detail", error}});
      if (train.counters().challenges != challenges)
        emit(nlohmann::ordered_json{{"event", "challenge"}, {"attempt", train.counters().challenges},
                                    {"to", tools::format_endpoint(peer)}});
    }
    // Sleep until a datagram, the deadline, the moment silence would begin, or the next
    // handshake step (every 10 ms at most, so retries and renewals go out on time).
    std::uint64_t wait_us = 10000;
    if (has_deadline) wait_us = std::min(wait_us, deadline_us - now);
    if (!silent) {
      const std::uint64_t quiet = train.silent_for_us(now);
      const std::uint64_t until_silence = settings.silence_us >= quiet ? settings.silence_us - quiet + 1 : 1;
      wait_us = std::min(wait_us, until_silence);
    }
    const int wait_ms = static_cast<int>((wait_us + 999) / 1000);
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
    const TrainOutcome o = train.accept(ByteSpan(buf.data(), buf.size()), now, &alert);
    if (o.event == TrainEvent::kAlert) {
      if (silent) emit(nlohmann::ordered_json{{"event", "resumed"}, {"from", tools::format_endpoint(from)}});
      silent = false;
      emit(tools::alert_to_json(alert));
    } else if (o.event == TrainEvent::kSessionOpen) {
      emit(nlohmann::ordered_json{{"event", "session"},
                                  {"session", hex64(train.session_id())},
                                  {"since_start_ms", (now - start_us) / 1000},
                                  {"from", tools::format_endpoint(from)}});
    } else {
      emit(nlohmann::ordered_json{{"event", "reject"},
                                  {"reason", reject_name(o.reason)},
                                  {"detail", reject_reason(o.reason)},
                                  {"bytes", buf.size()},
                                  {"from", tools::format_endpoint(from)}});
    }
    if (max_datagrams != 0 && datagrams >= max_datagrams) break;
  }
  emit(counters_json(train.counters(), datagrams));
  return status;
}

}  // namespace lxg::cli
