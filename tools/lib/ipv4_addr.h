// IPv4 addresses and "HOST:PORT" endpoints for the host tools (config files, --send, --bind).
// Addresses are host-order u32 (a.b.c.d = a << 24 | ...), the same as lxg::Config stores them.
#pragma once

#include <cstdint>
#include <string>

namespace lxg::tools {

struct Ipv4Endpoint {
  std::uint32_t ip = 0;
  std::uint16_t port = 0;
};

// Strict dotted quad: four decimal numbers 0..255, no leading '+', no spaces, no leading zeros
// beyond a lone "0" (so "010" cannot be mistaken for octal).
bool parse_ipv4(const std::string& text, std::uint32_t* ip);
std::string format_ipv4(std::uint32_t ip);

// "HOST:PORT" with HOST a dotted quad or a name resolved to IPv4 ("localhost"), PORT 1..65535
// (0 too when allow_port_zero: "bind any free port"). On failure *error names what is wrong.
bool parse_endpoint(const std::string& text, Ipv4Endpoint* out, std::string* error,
                    bool allow_port_zero = false);
std::string format_endpoint(const Ipv4Endpoint& e);

}  // namespace lxg::tools
