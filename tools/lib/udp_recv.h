// A UDP receiver for the host tools (`lxguard listen`, live lidar input, the session port of
// `lxguard run --send`): bind, then wait for one datagram at a time with a timeout, so callers
// can keep their own clocks running; send_to answers from the same socket.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tools/lib/ipv4_addr.h"

namespace lxg::tools {

// Largest UDP payload over IPv4; datagrams up to this size arrive whole.
inline constexpr std::size_t kMaxUdpPayload = 65507;

class UdpReceiver {
 public:
  enum class Wait { kDatagram, kTimeout, kInterrupted, kError };

  UdpReceiver() = default;
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  // Binds `at` (port 0: any free port; see port()). False with *error naming the address.
  bool bind(const Ipv4Endpoint& at, std::string* error);
  std::uint16_t port() const { return bound_.port; }
  const Ipv4Endpoint& address() const { return bound_; }

  // Waits up to timeout_ms (< 0: forever) for one datagram and puts it in *data (resized to
  // its length, which may be 0). kInterrupted when a signal arrived first.
  Wait receive(std::vector<std::uint8_t>* data, int timeout_ms, Ipv4Endpoint* from,
               std::string* error);
  // Sends one datagram from the bound socket (so that replies come back to it): the session
  // handshake of `lxguard listen` and `lxguard run --send`. False with *error when refused.
  bool send_to(const Ipv4Endpoint& to, const std::uint8_t* data, std::size_t size, std::string* error);

 private:
  int fd_ = -1;
  Ipv4Endpoint bound_{};
};

}  // namespace lxg::tools
