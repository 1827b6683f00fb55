// The detection chain of one frame (paper section V.B), from the raw XZ image to external
// components, all bit-exact to the OpenCV calls it replaces:
//
//   GaussianBlur(frame, 11x11, 0) -> absdiff(., GaussianBlur(background, 11x11, 0))
//   -> threshold(., t, 255, BINARY) -> dilate(., Mat(), n iterations)
//   -> findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) + boundingRect + contourArea
//
// Fused: the first three run as one sparse pass into a bit mask (imageops.h), dilation and
// labelling work on bits. The golden background is smoothed once (Background) and its mask
// "smoothed background > t" cached for the threshold in use, since wherever the frame is empty
// the mask is exactly the result.
#pragma once

#include <cstdint>

#include "lxguard/bitimage.h"
#include "lxguard/ccl.h"
#include "lxguard/dilate.h"
#include "lxguard/gaussian.h"
#include "lxguard/image.h"
#include "lxguard/limits.h"
#include "lxguard/status.h"

namespace lxg {

// The golden background, kept smoothed (the paper smooths it once, not every frame).
struct Background {
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::uint8_t smoothed[kMaxImagePixels]{};  // row stride = width
  BitImage above;         // smoothed > above_threshold, valid when above_threshold >= 0
  int above_threshold = -1;

  bool valid() const { return width > 0 && height > 0; }
  ConstImageView view() const { return ConstImageView(smoothed, width, height, width); }
};

// Smooths a raw background frame (a raster like the frames) into bg.
Status background_from_raw(ConstImageView raw, Background* bg, GaussianScratch* scratch);
// Takes an image that is already GaussianBlur(background) (e.g. saved by a tool).
Status background_from_smoothed(ConstImageView smoothed, Background* bg);
// Makes bg->above hold smoothed > t (no work when it already does).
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
