// The detection chain of one frame (paper section V.B), from the raw XZ image to external
// components, all bit-exact to the OpenCV calls it replaces:
//
//   GaussianBlur(frame, 11x11, 0) -> absdiff(., GaussianBlur(background, 11x11, 0))
//   -> threshold(., t, 255, BINARY) -> dilate(., Mat(), n iterations)
//   -> findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) + boundingRect + contourArea
//
// Fused: the first three run as one sparse pass into a bit mask (band.h: absdiff + threshold is
// the band [b - t, b + t]), dilation and labelling work on bits. The golden background is smoothed
// once (Background) and its band and mask "lower > 0" (= "smoothed background > t") cached for
// the threshold in use, since wherever the frame is empty the mask is exactly the result. A
// learned background (calibrate.h) only widens the band per pixel; the chain is the same.
#pragma once

#include <cstdint>

#include "lxguard/image/band.h"
#include "lxguard/image/bitimage.h"
#include "lxguard/image/ccl.h"
#include "lxguard/image/dilate.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/image.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/status.h"

namespace lxg {

// The background model: the golden background kept smoothed (the paper smooths it once, not
// every frame) and, when calibration learned the site's scatter (calibrate.h), a per-pixel
// tolerance on each side. At threshold t a pixel of the smoothed frame v is foreground when it
// leaves its band (band.h):
//   lower = max(0, smoothed - t - tolerance_down),  upper = min(255, smoothed + t + tolerance_up)
// With zero tolerance this is exactly the paper's |v - smoothed| > t, bit for bit.
struct Background {
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::uint8_t smoothed[kMaxImagePixels]{};        // row stride = width, like every plane here
  std::uint8_t tolerance_up[kMaxImagePixels]{};    // learned, 0 = none (the paper)
  std::uint8_t tolerance_down[kMaxImagePixels]{};
  bool learned = false;  // some tolerance is nonzero
  // Derived for threshold above_threshold (background_prepare); stale when it is -1.
  std::uint8_t lower[kMaxImagePixels]{};
  std::uint8_t upper[kMaxImagePixels]{};
  BitImage above;        // lower > 0: the result wherever the frame is empty (smoothed > t
                         // when nothing is learned)
  int above_threshold = -1;

  bool valid() const { return width > 0 && height > 0; }
  ConstImageView view() const { return plane(smoothed); }
  ConstImageView plane(const std::uint8_t* p) const { return ConstImageView(p, width, height, width); }
  ImageView mutable_plane(std::uint8_t* p) { return ImageView{p, width, height, width}; }
};

// Smooths a raw background frame (a raster like the frames) into bg; no tolerance.
Status background_from_raw(ConstImageView raw, Background* bg, GaussianScratch* scratch);
// Takes an image that is already GaussianBlur(background) (e.g. saved by a tool); no tolerance.
Status background_from_smoothed(ConstImageView smoothed, Background* bg);
// After changing smoothed or the tolerances in place: recomputes `learned` and marks the band
// stale (the next background_prepare rebuilds it).
void background_changed(Background* bg);
// Makes bg's band and mask hold for threshold t (no work when they already do).
Status background_prepare(Background* bg, std::uint8_t t);

struct DetectParams {
  std::uint8_t threshold = 9;           // THRESH_BINARY: difference > threshold
  std::uint16_t dilate_iterations = 13; // 3x3 iterations = one (2n+1) square
};

struct DetectScratch {
  GaussianScratch gaussian;
  BitImage binary;   // after threshold
  BitImage dilated;  // after dilation: what the components were found in
  BitDilateScratch dilate;
  CclScratch ccl;
};

struct DetectStats {
  CclStats ccl;
  std::uint32_t binary_pixels = 0;  // set pixels after threshold (before dilation)
};

// Components of one raw frame (same size as the background). On success `out` holds every
// external component (ccl.h for the order and fields). kResourceExhausted when more components
// than fit (the first ones are still in `out`): a fault, never "clear". scratch->dilated keeps
// the final mask for callers that want it (render). `stats` may be null.
Status detect_components(ConstImageView frame_raw, Background* bg, const DetectParams& params,
                         DetectScratch* scratch, ComponentList* out, DetectStats* stats = nullptr);

}  // namespace lxg
