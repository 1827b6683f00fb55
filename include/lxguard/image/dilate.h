// Dilation by a (2n+1) x (2n+1) square, bit-exact to cv::dilate(src, dst, Mat(), Point(-1,-1), n)
// (OpenCV turns n iterations of the 3 x 3 rectangle into one pass of the big square; pixels
// outside the image never contribute: REFERENCE.md section 3).
//
// Cost does not grow with n: the square is a row pass then a column pass, each a running max
// over a window of 2n+1 by the van Herk / Gil-Werman method (a prefix and a suffix max over
// blocks of 2n+1, then one max per pixel). The binary form does its row pass by filling each
// run of set bits widened by n, and its column pass on whole 32-pixel words. n = 0 copies.
// Views: 1 x 1 .. the compile-time max; dst the same size as src (set for the bit form); dst
// may be src itself.
#pragma once

#include <cstdint>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/image.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/status.h"

namespace lxg {

// Working memory of the 8-bit form (about 66 KB at 256 x 256): the row-pass image and row buffers.
struct DilateScratch {
  static constexpr std::size_t kRowLen = 3 * kMaxImageWidth;  // a row widened by n <= width-1
  std::uint8_t rows[kMaxImagePixels];
  std::uint8_t prefix[kRowLen];
  std::uint8_t suffix[kRowLen];
};

// Working memory of the binary form (about 8 KB): the row-pass result and one running row.
struct BitDilateScratch {
  BitImage rows;
  std::uint32_t run[kBitWordsPerRow];
};

Status dilate(ConstImageView src, ImageView dst, unsigned n, DilateScratch* scratch);
Status dilate_bits(const BitImage& src, BitImage* dst, unsigned n, BitDilateScratch* scratch);

}  // namespace lxg
