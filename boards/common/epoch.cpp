// hal/epoch.h on the boards: the contract (once per boot, never past 2^32 - 1, nothing issued
// that did not read back) over each board's store (board.h: board_epoch_last / _store).
#include "boards/common/board.h"
#include "hal/epoch.h"

namespace hal {
namespace {

std::uint32_t g_epoch = 0;

}  // namespace

Status boot_epoch_advance(BootEpoch* out) {
  if (out == nullptr) return Status(StatusCode::kInvalidArgument, "epoch: out is null");
  *out = BootEpoch{};
  out->store = lxg::fw::board_epoch_store_name();
  if (g_epoch != 0) {
    out->value = g_epoch;
    return Status(StatusCode::kFailedPrecondition, "epoch: already advanced in this boot");
  }
  const std::uint32_t last = lxg::fw::board_epoch_last();
  out->restarted = last == 0;
  if (last == 0xFFFFFFFFu) return Status(StatusCode::kResourceExhausted, "epoch: exhausted (2^32 - 1 boots)");
  const std::uint32_t next = last + 1;
  LXG_TRY(lxg::fw::board_epoch_store(next));
  g_epoch = next;
  out->value = next;
  return Status::ok();
}

std::uint32_t boot_epoch() { return g_epoch; }

}  // namespace hal
