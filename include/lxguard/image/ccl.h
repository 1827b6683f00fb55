// External connected components of a binary image, as OpenCV reports them with
// findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) + boundingRect + contourArea
// (REFERENCE.md section 3; checked against OpenCV 4.6 by tools/opencv-ref).
//
// - Foreground (nonzero / set bits) is 8-connected, background 4-connected; outside the image
//   is background (findContours pads the image with zeros).
// - A component is external when it touches the background reachable from outside; one lying
//   in another's hole (at any depth) is left out, as RETR_EXTERNAL does.
// - box = the component's pixel bounding box (= boundingRect of its contour);
//   pixels = its foreground pixels (holes and what lies in them not counted);
//   area_x2 = 2 x contourArea of its outer contour, exactly: with F the component with its holes
//   filled (and everything in them), the number of 2 x 2 windows with all four pixels in F
//   counts 2 and those with exactly three count 1. A pixel or a 1-pixel line has area 0, a
//   filled w x h rectangle (w-1)(h-1).
// - Order: OpenCV's, the reverse raster order of each component's first (topmost, then
//   leftmost) pixel: the component starting lowest in the image comes first.
// - At most kMaxComponents are reported. When there are more, the first kMaxComponents in raster
//   order are kept (still listed in reverse), stats->overflow counts the rest and the call
//   returns kResourceExhausted: a caller must treat the frame as a fault, never as "clear".
//
// Method: one pass over the image in runs (alternating background and foreground runs cover
// every row), union-find over runs with the smallest index as root, so that a component's root
// is its first run in raster order. The parent of a component in the nesting tree is the one
// holding the pixel just above its first pixel; external = parent is the outside. The area is
// summed over pairs of overlapping filled runs in adjacent rows in closed form. Cost grows with
// the number of runs, not pixels: a dilated detection mask of 160 x 160 has a few hundred.
#pragma once

#include <cstdint>
#include <type_traits>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/component.h"
#include "lxguard/image/image.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/static_vector.h"
#include "lxguard/base/status.h"

namespace lxg {

using ComponentList = StaticVector<Component, kMaxComponents>;

struct CclStats {
  std::uint32_t runs = 0;        // foreground and background runs
  std::uint32_t components = 0;  // all 8-connected foreground components, nested ones included
  std::uint32_t external = 0;    // external components found (reported + overflow)
  std::uint32_t overflow = 0;    // external components not reported for lack of room
};

// Working memory, sized for the worst image (every run one pixel): about 9 bytes per pixel of the
// compile-time maximum (600 KB at 256 x 256; 7 with 16-bit labels, 180 KB at 160 x 160). Keep
// one, statically; nothing persists.
struct CclScratch {
  static constexpr std::size_t kMaxRuns = kMaxImagePixels + 1;  // index 0 is "outside"
  using Column = std::conditional_t<(kMaxImageWidth <= 256), std::uint8_t, std::uint16_t>;
  // A run index (every run's parent, then its component number: both < kMaxRuns): 16 bits up to
  // 255 x 256 pixels (the firmware's 160 x 160 among them), else 32.
  using Label = std::conditional_t<(kMaxRuns <= 65536), std::uint16_t, std::uint32_t>;
  static constexpr std::uint16_t kOwn = 0x8000;      // info: the component is this slot's own
  static constexpr std::uint16_t kNone = 0x7FFF;     // info: no external component (outside)
  static constexpr std::uint16_t kOverflow = 0x7FFE; // info: external but not reported
  static_assert(kMaxComponents < kOverflow, "slot numbers fit 15 bits");

  struct FilledRun {
    std::uint16_t x0, x1;  // inclusive
    std::uint16_t slot;
  };

  Column x0[kMaxRuns];  // first and last column of each run
  Column x1[kMaxRuns];
  std::uint8_t fg[kMaxRuns];
  Label label[kMaxRuns];          // union-find parent, then the dense component number
  std::uint16_t info[kMaxRuns];   // per component: slot of its external component (| kOwn)
  std::uint32_t row_start[kMaxImageHeight + 1];
  Component slots[kMaxComponents];
  FilledRun filled[2][kMaxImageWidth];
  BitImage packed;  // the 8-bit entry point packs its input here
};

// Components of a bit image (set bits are foreground).
Status find_external_components(const BitImage& image, CclScratch* scratch, ComponentList* out,
                                CclStats* stats = nullptr);
// Components of an 8-bit image (nonzero pixels are foreground, as findContours takes them).
Status find_external_components(ConstImageView image, CclScratch* scratch, ComponentList* out,
                                CclStats* stats = nullptr);

}  // namespace lxg
