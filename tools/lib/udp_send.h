// A UDP sender for the host tools: `lxguard run --send HOST:PORT` (alerts to a train-side
// listener) and the tests that feed `lxguard listen`. One socket, one destination.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "tools/lib/ipv4_addr.h"

namespace lxg::tools {

class UdpSender {
 public:
  UdpSender() = default;
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  // Opens a socket for `to` (a broadcast address is allowed). False with *error on failure.
  bool open(const Ipv4Endpoint& to, std::string* error);
  // Same, from "HOST:PORT" (the --send argument).
  bool open_host_port(const std::string& host_port, std::string* error);
  // Sends one datagram; false with *error when the kernel refuses it or sends it short.
  bool send(const std::uint8_t* data, std::size_t size, std::string* error);
  const Ipv4Endpoint& destination() const { return to_; }

 private:
  int fd_ = -1;
  Ipv4Endpoint to_{};
};

}  // namespace lxg::tools
