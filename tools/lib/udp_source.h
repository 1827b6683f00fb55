// Live UDP input on the host: one socket bound to a port (the lidar's data or position port).
//
// The socket asks for a large receive buffer (the VLP-16 sends ~754 datagrams/s, 1508 in dual
// mode; a stalled reader should lose nothing for a second or more) and reads every datagram with
// MSG_TRUNC, so the true length is known: a datagram larger than the read buffer is reported as
// oversized and must be rejected, never decoded from its first bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "lxguard/base/span.h"

namespace lxg::tools {

struct ReceivedDatagram {
  ByteSpan payload;              // empty when oversized
  std::size_t true_length = 0;   // as sent, even when larger than the buffer
  bool oversized = false;
  std::uint32_t source_ip = 0;   // host byte order
  std::uint16_t source_port = 0;
};

class UdpSource {
 public:
  static constexpr std::size_t kBufferBytes = 2048;  // > 1206; anything longer is oversized
  static constexpr int kDefaultReceiveBuffer = 8 << 20;

  UdpSource() = default;
  UdpSource(const UdpSource&) = delete;
  UdpSource& operator=(const UdpSource&) = delete;
  ~UdpSource();

  // Binds to `port` on `bind_ip` (dotted quad; "0.0.0.0" = all interfaces), with SO_REUSEADDR and
  // the requested receive buffer. Port 0 picks a free port (see port()). False + *error on failure.
  bool open(std::uint16_t port, std::string* error, const std::string& bind_ip = "0.0.0.0",
            int receive_buffer_bytes = kDefaultReceiveBuffer);
  void close();

  // Waits up to timeout_ms (-1: forever). 1: *out holds a datagram (valid until the next call);
  // 0: timeout; -1: error (*error set).
  int receive(ReceivedDatagram* out, int timeout_ms, std::string* error);

  std::uint16_t port() const { return port_; }
  // The receive buffer the kernel granted (Linux reports twice the usable size).
  int receive_buffer_bytes() const { return rcvbuf_; }
  std::uint64_t oversized() const { return oversized_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  int rcvbuf_ = 0;
  std::uint64_t oversized_ = 0;
  std::uint8_t buffer_[kBufferBytes] = {};
};

}  // namespace lxg::tools
