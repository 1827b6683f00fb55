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
// Method: two passes over the image in runs (alternating background and foreground runs cover
// every row). Pass 1: union-find over runs with the smallest index as root, so that a
// component's root is its first run in raster order. Pass 2, in raster order, recomputes each
// row's runs from the image (they are not stored: only their labels are) and finishes them:
// every run's label becomes its component's "info" (the slot of the external component it
// belongs to), a new component taking its place in the nesting tree from the run just above
// its first pixel (external = that run is the outside); boxes, pixel counts and areas (summed
// over pairs of overlapping filled runs in adjacent rows in closed form) are accumulated in the
// same pass. Cost grows with the number of runs, not pixels: a dilated detection mask of
// 160 x 160 has a few hundred.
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

// Working memory, sized for the worst image (every run one pixel, a checkerboard): one label of
// 16 bits per run of the compile-time maximum (2 bytes per pixel: 51 KB at 160 x 160; 4 bytes
// per pixel beyond 255 x 256), plus two rows of runs. Keep one, statically; nothing persists.
struct CclScratch {
  static constexpr std::size_t kMaxRuns = kMaxImagePixels + 1;  // index 0 is "outside"
  using Column = std::conditional_t<(kMaxImageWidth <= 256), std::uint8_t, std::uint16_t>;
  // A run index (every run's union-find parent, both < kMaxRuns), then the run's info (below):
  // 16 bits up to 255 x 256 pixels (the firmware's 160 x 160 among them), else 32.
  using Label = std::conditional_t<(kMaxRuns <= 65536), std::uint16_t, std::uint32_t>;
  // info: the slot of the external component a run belongs to (its own component's, or for a
  // hole or a nested component its encloser's), | kOwn when the component is that slot's own.
  static constexpr std::uint16_t kOwn = 0x8000;
  static constexpr std::uint16_t kNone = 0x7FFF;     // no external component: the outside
  static constexpr std::uint16_t kOverflow = 0x7FFE; // external but not reported
  static_assert(kMaxComponents < kOverflow, "slot numbers fit 15 bits");

  // One row's runs, left to right; run i is foreground when (i & 1) != first_bg.
  struct RowRuns {
    std::uint32_t n = 0;
    std::uint8_t first_bg = 0;  // 1: the row starts with a background run
    Column x0[kMaxImageWidth];  // first and last column of each run
    Column x1[kMaxImageWidth];
    bool fg(std::uint32_t i) const { return ((i ^ first_bg) & 1u) == 0; }
  };

  struct FilledRun {
    std::uint16_t x0, x1;  // inclusive
    std::uint16_t slot;
  };

  Label label[kMaxRuns];
  RowRuns rows[2];  // this row's and the previous row's runs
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
