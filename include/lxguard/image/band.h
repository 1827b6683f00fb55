// Band threshold: the detection test of a background model with a per-pixel tolerance
// (calibrate.h). A pixel of the smoothed frame is foreground when it leaves its band:
//
//   bit = v < lower || v > upper
//
// The paper's test |v - b| > t is the band [b - t, b + t] clipped to 0..255 (lower = max(0, b - t),
// upper = min(255, b + t)), bit for bit: v > 255 and v < 0 never hold, exactly as |v - b| > t
// cannot hold past the ends. So one kernel serves the paper's golden frame and the learned model.
//
// The fused form takes the raw frame and smooths it on the way (gaussian.h), in one sparse pass:
// where the smoothed frame is zero for certain the result is just lower > 0, a mask the caller
// keeps with its bands (detect.h's Background), so those blocks cost a copy. Views: 1 x 1 .. the
// compile-time max, all the same size (kInvalidArgument otherwise).
#pragma once

#include <cstdint>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/image.h"
#include "lxguard/base/status.h"

namespace lxg {

// dst = (src < lower || src > upper) for an already smoothed image (calibration, tools).
Status band_bits(ConstImageView src, ConstImageView lower, ConstImageView upper, BitImage* dst);

// dst = band_bits(gaussian11(raw), lower, upper). `lower_nonzero` must be lower > 0 (its size
// is checked; its content is the caller's promise, see pack_bits in bitimage.h).
Status gaussian_band_bits(ConstImageView raw, ConstImageView lower, ConstImageView upper,
                          const BitImage& lower_nonzero, BitImage* dst, GaussianScratch* scratch);

}  // namespace lxg
