#include "tools/lib/os_random.h"

#include <sys/random.h>

#include <cerrno>
#include <cstring>

namespace lxg::tools {

bool os_random(std::uint8_t* out, std::size_t n, std::string* error) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t got = ::getrandom(out + done, n - done, 0);
    if (got < 0) {
      if (errno == EINTR) continue;
      *error = std::string("getrandom: ") + std::strerror(errno);
      return false;
    }
    done += static_cast<std::size_t>(got);
  }
  return true;
}

}  // namespace lxg::tools
