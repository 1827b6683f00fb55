#include "tools/lib/ipv4_addr.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdlib>

namespace lxg::tools {

bool parse_ipv4(const std::string& text, std::uint32_t* ip) {
  std::uint32_t value = 0;
  std::size_t i = 0;
  for (int part = 0; part < 4; ++part) {
    if (part > 0) {
      if (i >= text.size() || text[i] != '.') return false;
      ++i;
    }
    const std::size_t start = i;
    unsigned n = 0;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9' && i - start < 3)
      n = n * 10 + static_cast<unsigned>(text[i++] - '0');
    const std::size_t digits = i - start;
    if (digits == 0 || n > 255 || (digits > 1 && text[start] == '0')) return false;
    value = (value << 8) | n;
  }
  if (i != text.size()) return false;
  *ip = value;
  return true;
}

std::string format_ipv4(std::uint32_t ip) {
  return std::to_string(ip >> 24) + "." + std::to_string((ip >> 16) & 255) + "." +
         std::to_string((ip >> 8) & 255) + "." + std::to_string(ip & 255);
}

bool parse_endpoint(const std::string& text, Ipv4Endpoint* out, std::string* error,
                    bool allow_port_zero) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    *error = "'" + text + "': expected HOST:PORT";
    return false;
  }
  const std::string host = text.substr(0, colon), port_text = text.substr(colon + 1);
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (*end != '\0' || port < (allow_port_zero ? 0 : 1) || port > 65535) {
    *error = "'" + text + "': port must be " + (allow_port_zero ? "0" : "1") + "..65535";
    return false;
  }
  std::uint32_t ip = 0;
  if (!parse_ipv4(host, &ip)) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) {
      *error = "'" + host + "': not an IPv4 address or a known host name";
      return false;
    }
    ip = ntohl(reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr.s_addr);
    freeaddrinfo(res);
  }
  out->ip = ip;
  out->port = static_cast<std::uint16_t>(port);
  return true;
}

std::string format_endpoint(const Ipv4Endpoint& e) {
  return format_ipv4(e.ip) + ":" + std::to_string(e.port);
}

}  // namespace lxg::tools
