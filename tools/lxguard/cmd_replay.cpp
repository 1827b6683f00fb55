// lxguard replay: a capture's Ethernet frames, one per UDP datagram, to a host and port (QEMU's
// -netdev dgram), at the recorded pace, N times faster, or at a fixed rate.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "tools/lib/args.h"
#include "tools/lib/replay.h"
#include "tools/lib/udp_send.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

// QEMU's `-netdev stream` (server=on) over TCP: each frame preceded by its length, 4 bytes big
// endian (BOARDS.md). TCP's flow control means nothing is dropped when the emulated MAC's ring
// is full: the replay waits instead, so a test over it does not depend on the host's load.
class StreamSender {
 public:
  ~StreamSender() {
    if (fd_ >= 0) ::close(fd_);
  }
  // Connects, retrying for up to 10 s while QEMU starts listening.
  bool open(const std::string& host_port, std::string* error) {
    tools::Ipv4Endpoint to{};
    if (!tools::parse_endpoint(host_port, &to, error)) return false;
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(to.port);
    a.sin_addr.s_addr = htonl(to.ip);
    for (int attempt = 0; attempt < 100; ++attempt) {
      fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
      if (fd_ < 0) break;
      if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) {
        const int one = 1;
        ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        return true;
      }
      ::close(fd_);
      fd_ = -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    *error = "cannot connect to " + host_port + ": " + std::strerror(errno);
    return false;
  }
  bool send(const std::uint8_t* data, std::size_t size, std::string* error) {
    std::uint8_t buf[4 + 65536];
    if (size > 65536) {
      *error = "frame longer than 64 KiB";
      return false;
    }
    const auto n = static_cast<std::uint32_t>(size);
    buf[0] = static_cast<std::uint8_t>(n >> 24);
    buf[1] = static_cast<std::uint8_t>(n >> 16);
    buf[2] = static_cast<std::uint8_t>(n >> 8);
    buf[3] = static_cast<std::uint8_t>(n);
    std::memcpy(buf + 4, data, size);
    std::size_t done = 0;
    while (done < size + 4) {
      const ssize_t w = ::send(fd_, buf + done, size + 4 - done, MSG_NOSIGNAL);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        *error = std::string("stream send: ") + (w < 0 ? std::strerror(errno) : "connection closed");
        return false;
      }
      done += static_cast<std::size_t>(w);
    }
    return true;
  }

 private:
  int fd_ = -1;
};

}  // namespace

int cmd_replay(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F --to HOST:PORT [options]",
      "Sends every Ethernet frame of a capture as one UDP datagram to HOST:PORT, the way QEMU's\n"
      "`-netdev dgram` carries frames to an emulated MAC: at the recorded pace, --speed times\n"
      "faster, or at a fixed --rate-pps. With --stream, over TCP to `-netdev stream` instead: no\n"
      "frame is ever dropped, the replay waits when the emulated node falls behind. Prints one\n"
      "summary line on stderr.",
      {{"pcap", "F", "the capture (pcap or pcapng, Ethernet)"},
       {"to", "HOST:PORT", "where to send the datagrams (e.g. 127.0.0.1:5555)"},
       {"speed", "N", "replay N times faster than recorded (default 1; 0.01..10000)"},
       {"rate-pps", "N", "send at N frames per second instead of the recorded pace"},
       {"loop", "K", "send the capture K times back to back (default 1)"},
       {"gap-after", "N", "after N frames, fall silent for --gap-ms, then go on"},
       {"gap-ms", "T", "the length of that silence (default 2000)"},
       {"stream", nullptr, "connect over TCP to QEMU's -netdev stream (length-prefixed frames) instead of UDP"},
       {"schedule", nullptr, "print 'index offset_us bytes' per frame instead of sending"}},
      &code);
  if (!args) return code;
  std::string error;
  auto speed = args->get_double("speed", 1.0, 0.01, 10000.0, &error);
  auto rate = speed ? args->get_double("rate-pps", 0.0, 0.0, 1e6, &error) : std::nullopt;
  auto loops = rate ? args->get_int("loop", 1, 1, 100000, &error) : std::nullopt;
  auto gap_after = loops ? args->get_int("gap-after", 0, 0, INT64_MAX, &error) : std::nullopt;
  auto gap_ms = gap_after ? args->get_int("gap-ms", 2000, 1, 3600000, &error) : std::nullopt;
  if (!gap_ms) {
    std::fprintf(stderr, "lxguard replay: %s\n", error.c_str());
    return 2;
  }
  if (args->has("rate-pps") && *rate <= 0) {
    std::fprintf(stderr, "lxguard replay: --rate-pps: expected a rate above 0\n");
    return 2;
  }
  if (args->has("speed") && args->has("rate-pps")) {
    std::fprintf(stderr, "lxguard replay: give --speed or --rate-pps, not both\n");
    return 2;
  }
  if (!args->has("pcap")) {
    std::fprintf(stderr, "lxguard replay: --pcap F is required\n");
    return 2;
  }
  const bool schedule_only = args->has("schedule");
  if (!schedule_only && !args->has("to")) {
    std::fprintf(stderr, "lxguard replay: --to HOST:PORT is required\n");
    return 2;
  }
  const bool stream = args->has("stream");
  tools::UdpSender sender;
  StreamSender stream_sender;
  if (!schedule_only && (stream ? !stream_sender.open(args->get("to"), &error) : !sender.open_host_port(args->get("to"), &error))) {
    std::fprintf(stderr, "lxguard replay: --to: %s\n", error.c_str());
    return 2;
  }
  std::vector<tools::ReplayFrame> frames;
  if (!tools::load_capture_frames(args->get("pcap"), &frames, &error)) {
    std::fprintf(stderr, "lxguard replay: %s\n", error.c_str());
    return 2;
  }
  tools::ReplayPace pace;
  pace.speed = *speed;
  pace.rate_pps = *rate;
  pace.loops = static_cast<std::uint32_t>(*loops);
  pace.gap_after = static_cast<std::uint64_t>(*gap_after);
  pace.gap_ms = static_cast<std::uint32_t>(*gap_ms);
  const std::vector<std::uint64_t> at = tools::replay_schedule_us(frames, pace);

  if (schedule_only) {
    for (std::size_t i = 0; i < at.size(); ++i)
      std::printf("%zu %llu %zu\n", i, static_cast<unsigned long long>(at[i]), frames[i % frames.size()].bytes.size());
    return 0;
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  std::uint64_t sent = 0, bytes = 0;
  for (std::size_t i = 0; i < at.size(); ++i) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(at[i]));
    const tools::ReplayFrame& f = frames[i % frames.size()];
    if (!(stream ? stream_sender.send(f.bytes.data(), f.bytes.size(), &error) : sender.send(f.bytes.data(), f.bytes.size(), &error))) {
      std::fprintf(stderr, "lxguard replay: frame %zu: %s\n", i, error.c_str());
      return 1;
    }
    ++sent;
    bytes += f.bytes.size();
  }
  const double secs = std::chrono::duration<double>(Clock::now() - start).count();
  std::fprintf(stderr, "replay: sent %llu frames, %llu bytes in %.3f s (%.0f frames/s)\n",
               static_cast<unsigned long long>(sent), static_cast<unsigned long long>(bytes), secs,
               secs > 0 ? static_cast<double>(sent) / secs : 0.0);
  return 0;
}

}  // namespace lxg::cli
