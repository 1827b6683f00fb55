// hal/uplink.h until the ESP-AT Wi-Fi driver lands (issue 15, branch `uplink`): an uplink that
// is honestly down. The node application turns that into a reported FAULT (uplink_down) and
// keeps working; nothing pretends a message went out.
//
// STAND-IN: weak definitions, so that the real driver replaces them by linking its own (strong)
// hal::uplink_send and hal::uplink_ready, with no edit here; delete this file then.
#include "hal/uplink.h"

namespace hal {

__attribute__((weak)) Status uplink_send(ByteSpan) {
  return Status(StatusCode::kUnavailable, "uplink: no Wi-Fi driver on this board yet (issue 15)");
}

__attribute__((weak)) bool uplink_ready() { return false; }

}  // namespace hal
