#include "tools/lib/udp_recv.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lxg::tools {

UdpReceiver::~UdpReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpReceiver::bind(const Ipv4Endpoint& at, std::string* error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    *error = std::string("udp socket: ") + std::strerror(errno);
    return false;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(at.port);
  a.sin_addr.s_addr = htonl(at.ip);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0) {
    *error = "cannot bind udp " + format_endpoint(at) + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  socklen_t len = sizeof(a);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  bound_ = {ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)};
  return true;
}

UdpReceiver::Wait UdpReceiver::receive(std::vector<std::uint8_t>* data, int timeout_ms,
                                       Ipv4Endpoint* from, std::string* error) {
  if (fd_ < 0) {
    *error = "udp receive: socket not bound";
    return Wait::kError;
  }
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms < 0 ? -1 : timeout_ms);
  if (r < 0) {
    if (errno == EINTR) return Wait::kInterrupted;
    *error = std::string("udp poll: ") + std::strerror(errno);
    return Wait::kError;
  }
  if (r == 0) return Wait::kTimeout;
  data->resize(kMaxUdpPayload);
  sockaddr_in a{};
  socklen_t len = sizeof(a);
  const ssize_t n = ::recvfrom(fd_, data->data(), data->size(), 0, reinterpret_cast<sockaddr*>(&a), &len);
  if (n < 0) {
    if (errno == EINTR) return Wait::kInterrupted;
    *error = std::string("udp receive: ") + std::strerror(errno);
    return Wait::kError;
  }
  data->resize(static_cast<std::size_t>(n));
  if (from) *from = {ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)};
  return Wait::kDatagram;
}

bool UdpReceiver::send_to(const Ipv4Endpoint& to, const std::uint8_t* data, std::size_t size,
                          std::string* error) {
  if (fd_ < 0) {
    *error = "udp send: socket not bound";
    return false;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(to.port);
  a.sin_addr.s_addr = htonl(to.ip);
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  if (n < 0 || static_cast<std::size_t>(n) != size) {
    *error = "udp send to " + format_endpoint(to) + ": " + (n < 0 ? std::strerror(errno) : "short send");
    return false;
  }
  return true;
}

}  // namespace lxg::tools
