#include "tools/lib/udp_source.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lxg::tools {

UdpSource::~UdpSource() { close(); }

void UdpSource::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpSource::open(std::uint16_t port, std::string* error, const std::string& bind_ip, int receive_buffer_bytes) {
  close();
  const std::string where = "udp " + bind_ip + ":" + std::to_string(port);
  in_addr addr{};
  if (inet_pton(AF_INET, bind_ip.c_str(), &addr) != 1) {
    *error = where + ": not an IPv4 address";
    return false;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) {
    *error = where + ": socket: " + std::strerror(errno);
    return false;
  }
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  // SO_RCVBUFFORCE (root) passes net.core.rmem_max; fall back to the capped SO_RCVBUF.
  if (setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &receive_buffer_bytes, sizeof receive_buffer_bytes) != 0)
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
  socklen_t len = sizeof rcvbuf_;
  getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf_, &len);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  sa.sin_addr = addr;
  if (bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    *error = where + ": bind: " + std::strerror(errno);
    close();
    return false;
  }
  socklen_t sl = sizeof sa;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &sl);
  port_ = ntohs(sa.sin_port);
  return true;
}

int UdpSource::receive(ReceivedDatagram* out, int timeout_ms, std::string* error) {
  if (fd_ < 0) {
    *error = "udp: not open";
    return -1;
  }
  pollfd p{fd_, POLLIN, 0};
  const int r = poll(&p, 1, timeout_ms);
  if (r == 0) return 0;
  if (r < 0) {
    if (errno == EINTR) return 0;
    *error = std::string("udp: poll: ") + std::strerror(errno);
    return -1;
  }
  sockaddr_in from{};
  socklen_t fl = sizeof from;
  // MSG_TRUNC: the return value is the datagram's real length even when it exceeds the buffer.
  const ssize_t n = recvfrom(fd_, buffer_, sizeof buffer_, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &fl);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return 0;
    *error = std::string("udp: recvfrom: ") + std::strerror(errno);
    return -1;
  }
  *out = ReceivedDatagram{};
  out->true_length = static_cast<std::size_t>(n);
  out->oversized = out->true_length > sizeof buffer_;
  if (out->oversized) ++oversized_;
  else out->payload = ByteSpan(buffer_, out->true_length);
  out->source_ip = ntohl(from.sin_addr.s_addr);
  out->source_port = ntohs(from.sin_port);
  return 1;
}

}  // namespace lxg::tools
