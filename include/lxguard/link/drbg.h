// HMAC-DRBG (NIST SP 800-90A rev. 1, section 10.1.2, HMAC-SHA256, no prediction resistance): the
// node's source of unpredictable session nonces. The boards have no RNG peripheral we can rely
// on (QEMU's Zynq model has none), so the node builds its randomness from what it has:
//
//   seed  = the long-term node key(s)      secret: an attacker without the key cannot predict
//                                           the output, whatever else he knows
//         + the boot epoch                 never repeats (non-volatile counter, issue 13): after
//                                           a reset the stream is new even if nothing else is
//         + the node id, a personalisation string
//   stir  = jitter: timer LSBs at packet arrival, lidar timestamps, the node clock at each
//           challenge; mixed in as SP 800-90A "additional input" at every generate
//
// What it relies on: the key's secrecy and the epoch's uniqueness. The jitter is a bonus (it
// makes two nodes that share a key and an epoch by mistake diverge, and hides the stream from an
// attacker who later learns the key but not the jitter); no claim of entropy is made for it.
// A nonce here never needs to be secret, only never reused and not predictable in advance by an
// attacker who could then pre-record the node's answers: both follow from the above.
//
// The reseed counter of SP 800-90A (2^48 requests) is far beyond a node's life (one nonce per
// session, a session a minute); generate refuses past it anyway.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/link/crypto.h"

namespace lxg {

class HmacDrbg {
 public:
  // Instantiate from seed material (any length; the caller concatenates nothing: pass up to three
  // parts). The previous state, if any, is overwritten.
  void instantiate(ByteSpan part1, ByteSpan part2 = ByteSpan(), ByteSpan part3 = ByteSpan());
  // Mixes more input into the state (a "reseed" without entropy claim). Cheap enough per sweep:
  // four HMAC computations.
  void stir(ByteSpan input);
  // Fills out (up to kMaxDrbgRequestBytes) and updates the state with `additional`. False when
  // not instantiated, the request is too large, or the reseed counter is exhausted.
  [[nodiscard]] bool generate(MutableByteSpan out, ByteSpan additional = ByteSpan());
  bool instantiated() const { return ready_; }

 private:
  void update(ByteSpan a, ByteSpan b = ByteSpan(), ByteSpan c = ByteSpan());

  std::uint8_t k_[kSha256DigestBytes] = {};
  std::uint8_t v_[kSha256DigestBytes] = {};
  std::uint64_t requests_ = 0;
  bool ready_ = false;
};

inline constexpr std::size_t kMaxDrbgRequestBytes = 65536 / 8;  // 2^19 bits (SP 800-90A table 2)

}  // namespace lxg
