// What the firmware knows about itself at boot: the part of its image a site bundle is bound to,
// its board's name, and the fixed place its site bundle is loaded to (lxguard/site/bundle.h).
//
//   sama5d3    the image as AT91Bootstrap loaded it at 0x20000000; the bundle slot at
//              0x20400000 (image base + 4 MiB, 1 MiB): the card file holds the image padded to
//              4 MiB, then the bundle (`lxguard bundle --card`), and the bootstrap loads it whole.
//   zynq-qemu  the same addresses; QEMU loads the bundle with
//              `-device loader,file=site.bundle,addr=0x20400000,force-raw=on`.
//   host       whatever the simulated HAL was given (sim::set_image, sim::set_bundle).
// The linker scripts keep the slot out of every section and loaded segment (nothing zeroes or
// overwrites it); a slot that nobody filled holds whatever RAM held: the bundle's checks decide.
//
// Threading: any; the spans stay valid for the life of the firmware.
#pragma once

#include "hal/types.h"

namespace hal {

// The image's bound part: from its first byte to the end of its read-only sections (code,
// constants). lxg::image_bound_part() finds the same bytes in firmware.bin.
ByteSpan image_bound_part();

// The board's name as bundles record it: "sama5d3", "zynq-qemu", "host".
const char* image_board();

// The bytes of the bundle slot (kBundleSlotBytes on the boards).
ByteSpan bundle_slot();

}  // namespace hal
