// hal/image.h for both boards: the image's bound part and the bundle slot, from the linker
// script's symbols (linker/armv7a-sections.ld).
#include "boards/common/board.h"
#include "hal/image.h"

extern "C" char __image_start[], __image_ro_end[];
extern "C" char __bundle_slot_start[], __bundle_slot_end[];

namespace hal {
namespace {
ByteSpan between(const char* begin, const char* end) {
  return ByteSpan(reinterpret_cast<const std::uint8_t*>(begin), static_cast<std::size_t>(end - begin));
}
}  // namespace

ByteSpan image_bound_part() { return between(__image_start, __image_ro_end); }

const char* image_board() { return lxg::fw::board_name(); }

ByteSpan bundle_slot() { return between(__bundle_slot_start, __bundle_slot_end); }

}  // namespace hal
