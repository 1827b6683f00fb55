// lxguard esp-sim: a simulated ESP-AT Wi-Fi module on a TCP socket (the node's UART, e.g.
// QEMU's `-serial tcp:127.0.0.1:PORT` for the zynq-qemu board's UART1), forwarding each datagram
// the node sends as a real UDP datagram to the train side, and the train side's datagrams back to
// the node as +IPD. Fault injection per tools/lib/esp_sim.h.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/lib/args.h"
#include "tools/lib/esp_sim.h"
#include "tools/lib/ipv4_addr.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::uint64_t monotonic_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000000u;
}

int fail(const std::string& why) {
  std::fprintf(stderr, "lxguard esp-sim: %s\n", why.c_str());
  return 2;
}

void emit(const std::string& line) {
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

sockaddr_in to_sockaddr(const tools::Ipv4Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(e.ip);
  a.sin_port = htons(e.port);
  return a;
}

std::uint16_t bound_port(int fd) {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

// The serial side: "tcp:HOST:PORT" connects (retrying until the deadline, for a QEMU that
// listens with server=on), "listen:HOST:PORT" accepts one connection (QEMU connects as client).
int open_serial(const std::string& spec, std::uint64_t deadline_ms, std::string* error) {
  const bool listen_mode = spec.rfind("listen:", 0) == 0;
  if (!listen_mode && spec.rfind("tcp:", 0) != 0) {
    *error = "--serial: expected tcp:HOST:PORT or listen:HOST:PORT, got '" + spec + "'";
    return -1;
  }
  tools::Ipv4Endpoint ep;
  if (!tools::parse_endpoint(spec.substr(listen_mode ? 7 : 4), &ep, error, listen_mode)) {
    *error = "--serial: " + *error;
    return -1;
  }
  sockaddr_in a = to_sockaddr(ep);
  if (!listen_mode) {
    while (!g_stop) {
      const int fd = socket(AF_INET, SOCK_STREAM, 0);
      if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
      close(fd);
      if (monotonic_ms() >= deadline_ms) break;
      usleep(50000);
    }
    *error = "--serial: nothing accepted a connection on " + tools::format_endpoint(ep);
    return -1;
  }
  const int ls = socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  setsockopt(ls, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (bind(ls, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(ls, 1) != 0) {
    *error = "--serial: cannot listen on " + tools::format_endpoint(ep) + ": " + std::strerror(errno);
    close(ls);
    return -1;
  }
  emit(nlohmann::ordered_json{{"event", "serial_listening"}, {"port", bound_port(ls)}}.dump());
  pollfd p{ls, POLLIN, 0};
  while (!g_stop && monotonic_ms() < deadline_ms) {
    if (poll(&p, 1, 100) > 0) {
      const int fd = accept(ls, nullptr, nullptr);
      close(ls);
      return fd;
    }
  }
  close(ls);
  *error = "--serial: no connection on " + spec;
  return -1;
}

}  // namespace

int cmd_esp_sim(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--serial tcp:HOST:PORT|listen:HOST:PORT --train HOST:PORT [options]",
      "A simulated ESP32 running ESP-AT, on the node's UART (a TCP socket: QEMU -serial tcp:...).\n"
      "Datagrams the node sends go to --train as UDP from a local port (printed in the \"udp\" line);\n"
      "datagrams arriving on that port go back to the node as +IPD. JSON Lines on stdout: serial,\n"
      "udp, link_open, fault_start, fault_end, recovered (first datagram forwarded after a fault's\n"
      "end, with after_ms) and a summary on exit (the node closed the serial side, --duration-ms,\n"
      "or a signal).\n"
      "Faults: --faults KIND@START_MS+DURATION_MS[,...], times after the node first opened its UDP\n"
      "connection; KIND: disconnect, error, reboot, slow, prompt.",
      {{"serial", "SPEC", "tcp:HOST:PORT to connect to (retried for --connect-ms), listen:HOST:PORT to accept"},
       {"train", "HOST:PORT", "where the node's datagrams go (lxguard listen --udp PORT)"},
       {"udp-bind", "PORT", "local UDP port for the train side's datagrams (default 0: any free port)"},
       {"ssid", "S", "the access point's SSID (default lxguard-test)"},
       {"passphrase", "P", "its passphrase (default level-crossing)"},
       {"faults", "LIST", "faults to inject, e.g. disconnect@3000+2000,reboot@8000+1500"},
       {"slow-ms", "MS", "delay per answer during a slow fault (default 60)"},
       {"join-ms", "MS", "time an association takes (default 300)"},
       {"connect-ms", "MS", "how long to wait for the serial connection (default 10000)"},
       {"duration-ms", "MS", "exit after MS (default: when the serial side closes)"}},
      &code);
  if (!args) return code;
  if (!args->positional().empty()) return fail("unexpected argument '" + args->positional()[0] + "'");
  if (!args->has("serial")) return fail("--serial is required");
  if (!args->has("train")) return fail("--train HOST:PORT is required");
  std::string error;
  tools::EspSimOptions opt;
  opt.ssid = args->get("ssid", opt.ssid);
  opt.passphrase = args->get("passphrase", opt.passphrase);
  const auto slow_ms = args->get_int("slow-ms", opt.slow_ms, 0, 60000, &error);
  const auto join_ms = args->get_int("join-ms", opt.join_ms, 0, 60000, &error);
  const auto connect_ms = args->get_int("connect-ms", 10000, 1, 600000, &error);
  const auto duration_ms = args->get_int("duration-ms", 0, 1, INT64_MAX / 2, &error);
  const auto udp_bind = args->get_int("udp-bind", 0, 0, 65535, &error);
  if (!slow_ms || !join_ms || !connect_ms || !duration_ms || !udp_bind) return fail(error);
  opt.slow_ms = static_cast<std::uint32_t>(*slow_ms);
  opt.join_ms = static_cast<std::uint32_t>(*join_ms);
  if (args->has("faults") && !tools::parse_esp_faults(args->get("faults"), &opt.faults, &error)) return fail(error);
  tools::Ipv4Endpoint train;
  if (!tools::parse_endpoint(args->get("train"), &train, &error)) return fail("--train: " + error);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  const int udp = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in local = to_sockaddr({0x7F000001u, static_cast<std::uint16_t>(*udp_bind)});
  if (udp < 0 || bind(udp, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0)
    return fail("cannot bind UDP 127.0.0.1:" + std::to_string(*udp_bind) + ": " + std::strerror(errno));
  emit(nlohmann::ordered_json{{"event", "udp"}, {"port", bound_port(udp)}, {"train", tools::format_endpoint(train)}}.dump());

  const std::uint64_t start_ms = monotonic_ms();
  const int serial = open_serial(args->get("serial"), start_ms + static_cast<std::uint64_t>(*connect_ms), &error);
  if (serial < 0) {
    close(udp);
    return fail(error);
  }
  const int one = 1;
  setsockopt(serial, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  emit(nlohmann::ordered_json{{"event", "serial"}, {"spec", args->get("serial")}}.dump());

  tools::EspSim sim(opt);
  const sockaddr_in train_addr = to_sockaddr(train);
  const bool has_duration = args->has("duration-ms");
  std::vector<std::uint8_t> buf(65536);
  int status = 0;
  while (!g_stop) {
    const std::uint64_t now = monotonic_ms() - start_ms;
    if (has_duration && now >= static_cast<std::uint64_t>(*duration_ms)) break;
    // Time moves for the model only through these calls: answer, forward, report.
    std::string out = sim.take_serial(now);
    for (std::size_t off = 0; off < out.size();) {
      const ssize_t n = write(serial, out.data() + off, out.size() - off);
      if (n <= 0) {
        g_stop = 1;
        break;
      }
      off += static_cast<std::size_t>(n);
    }
    for (const auto& d : sim.take_datagrams())
      if (sendto(udp, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&train_addr), sizeof train_addr) < 0)
        std::fprintf(stderr, "lxguard esp-sim: sendto %s: %s\n", tools::format_endpoint(train).c_str(), std::strerror(errno));
    for (const auto& e : sim.take_events()) emit(e);

    const std::uint64_t due = sim.next_due_ms();
    const int wait_ms = due == UINT64_MAX ? 20 : static_cast<int>(due > now ? std::min<std::uint64_t>(due - now, 20) : 0);
    pollfd p[2] = {{serial, POLLIN, 0}, {udp, POLLIN, 0}};
    if (poll(p, 2, wait_ms) < 0) {
      if (errno == EINTR) continue;
      status = 1;
      break;
    }
    const std::uint64_t t = monotonic_ms() - start_ms;
    if (p[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      const ssize_t n = read(serial, buf.data(), buf.size());
      if (n <= 0) break;  // the node's side closed (QEMU exited)
      sim.from_node(buf.data(), static_cast<std::size_t>(n), t);
    }
    if (p[1].revents & POLLIN) {
      const ssize_t n = recv(udp, buf.data(), buf.size(), 0);
      if (n > 0) sim.from_train(std::vector<std::uint8_t>(buf.begin(), buf.begin() + n), t);
    }
  }
  for (const auto& e : sim.take_events()) emit(e);
  emit(sim.summary_json());
  close(serial);
  close(udp);
  return status;
}

}  // namespace lxg::cli
