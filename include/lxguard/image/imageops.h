// Pixel-wise kernels of the background subtraction (REFERENCE.md section 3), bit-exact to
// cv::absdiff and cv::threshold(THRESH_BINARY, maxval 255) on CV_8U, and their fused forms.
//
//   absdiff:    dst = a > b ? a - b : b - a
//   threshold:  dst = src > t ? 255 : 0            (strictly greater)
//
// The fused kernels compute threshold(absdiff(GaussianBlur(raw), background_smoothed), t) in
// one pass with no intermediate image: where the smoothed frame is zero for certain (no nonzero
// raw pixel within 5 rows and columns, see gaussian.h) the result is just background > t, so
// those blocks cost nothing but a copy. Every view: 1 x 1 .. the compile-time max, all the same
// size (kInvalidArgument otherwise). The pixel-wise kernels may write over either input (the very
// same view); the fused ones over `raw` only, never over the background.
#pragma once

#include <cstdint>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/image.h"
#include "lxguard/base/status.h"

namespace lxg {

Status absdiff(ConstImageView a, ConstImageView b, ImageView dst);
Status threshold(ConstImageView src, std::uint8_t t, ImageView dst);
Status absdiff_threshold(ConstImageView a, ConstImageView b, std::uint8_t t, ImageView dst);

// Bit form of threshold: bit = src > t.
Status threshold_bits(ConstImageView src, std::uint8_t t, BitImage* dst);

// dst = threshold(absdiff(gaussian11(raw), background_smoothed), t), 0/255 bytes.
Status gaussian_absdiff_threshold(ConstImageView raw, ConstImageView background_smoothed,
                                  std::uint8_t t, ImageView dst, GaussianScratch* scratch);

// The same as bits. `background_above_t` must be threshold_bits(background_smoothed, t) for the
// same t (the caller keeps it with the background: see detect.h); its size is checked.
Status gaussian_absdiff_threshold_bits(ConstImageView raw, ConstImageView background_smoothed,
                                       const BitImage& background_above_t, std::uint8_t t,
                                       BitImage* dst, GaussianScratch* scratch);

}  // namespace lxg
