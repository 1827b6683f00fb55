#include "tools/lib/udp_send.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lxg::tools {

UdpSender::~UdpSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpSender::open(const Ipv4Endpoint& to, std::string* error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    *error = std::string("udp socket: ") + std::strerror(errno);
    return false;
  }
  const int yes = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &yes, sizeof(yes));  // harmless for unicast
  to_ = to;
  return true;
}

bool UdpSender::open_host_port(const std::string& host_port, std::string* error) {
  Ipv4Endpoint to;
  return parse_endpoint(host_port, &to, error) && open(to, error);
}

bool UdpSender::send(const std::uint8_t* data, std::size_t size, std::string* error) {
  if (fd_ < 0) {
    *error = "udp send: socket not open";
    return false;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(to_.port);
  a.sin_addr.s_addr = htonl(to_.ip);
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  if (n < 0 || static_cast<std::size_t>(n) != size) {
    *error = "udp send to " + format_endpoint(to_) + ": " +
             (n < 0 ? std::strerror(errno) : "short send");
    return false;
  }
  return true;
}

}  // namespace lxg::tools
