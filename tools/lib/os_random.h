// Random bytes from the operating system (getrandom(2)) for the host tools' session nonces and
// boot epochs. The firmware has no such source and builds its own (lxguard/link/drbg.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace lxg::tools {

// Fills out[0, n); false with *error when the kernel refuses.
bool os_random(std::uint8_t* out, std::size_t n, std::string* error);

}  // namespace lxg::tools
