#include "lxguard/link/drbg.h"

#include <cstring>

namespace lxg {
namespace {
constexpr std::uint64_t kReseedInterval = std::uint64_t{1} << 48;
}

// HMAC_DRBG_Update (SP 800-90A 10.1.2.2) over the concatenation a || b || c.
void HmacDrbg::update(ByteSpan a, ByteSpan b, ByteSpan c) {
  const bool provided = !a.empty() || !b.empty() || !c.empty();
  for (std::uint8_t round = 0; round < (provided ? 2 : 1); ++round) {
    HmacSha256 mac(ByteSpan(k_, sizeof k_));
    mac.update(v_, sizeof v_);
    mac.update(&round, 1);
    mac.update(a);
    mac.update(b);
    mac.update(c);
    mac.finish(k_);
    mac.set_key(ByteSpan(k_, sizeof k_));
    mac.update(v_, sizeof v_);
    mac.finish(v_);
  }
}

void HmacDrbg::instantiate(ByteSpan part1, ByteSpan part2, ByteSpan part3) {
  std::memset(k_, 0x00, sizeof k_);
  std::memset(v_, 0x01, sizeof v_);
  update(part1, part2, part3);
  requests_ = 0;
  ready_ = true;
}

void HmacDrbg::stir(ByteSpan input) {
  if (ready_ && !input.empty()) update(input);
}

bool HmacDrbg::generate(MutableByteSpan out, ByteSpan additional) {
  if (!ready_ || out.size() > kMaxDrbgRequestBytes || requests_ >= kReseedInterval) return false;
  if (!additional.empty()) update(additional);
  HmacSha256 mac(ByteSpan(k_, sizeof k_));
  std::size_t done = 0;
  while (done < out.size()) {
    mac.update(v_, sizeof v_);
    mac.finish(v_);
    const std::size_t n = out.size() - done < sizeof v_ ? out.size() - done : sizeof v_;
    std::memcpy(out.data() + done, v_, n);
    done += n;
  }
  update(additional);
  ++requests_;
  return true;
}

}  // namespace lxg
