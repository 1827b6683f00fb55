#include "lxguard/image/bitimage.h"

#include <cstring>

namespace lxg {

Status check_view(ConstImageView v, const char* reason) {
  if (v.data == nullptr || v.width == 0 || v.height == 0 || v.width > kMaxImageWidth ||
      v.height > kMaxImageHeight || v.stride < v.width)
    return Status(StatusCode::kInvalidArgument, reason);
  return Status::ok();
}

Status bit_image_reset(BitImage* img, std::uint16_t width, std::uint16_t height) {
  if (img == nullptr || width == 0 || height == 0 || width > kMaxImageWidth ||
      height > kMaxImageHeight)
    return Status(StatusCode::kOutOfRange, "bitimage: size outside 1x1 .. the compile-time max");
  img->width = width;
  img->height = height;
  // The rows are contiguous: one call (the padding words past the row's width are cleared too).
  std::memset(img->words[0], 0, height * sizeof img->words[0]);
  return Status::ok();
}

Status pack_bits_above(ConstImageView src, std::uint8_t t, BitImage* dst) {
  LXG_TRY(check_view(src, "pack_bits: bad source image"));
  LXG_TRY(bit_image_reset(dst, src.width, src.height));
  for (std::size_t y = 0; y < src.height; ++y) {
    const std::uint8_t* s = src.row(y);
    std::uint32_t* d = dst->row(y);
    for (std::size_t x0 = 0; x0 < src.width; x0 += 32) {
      const std::size_t n = src.width - x0 < 32 ? src.width - x0 : 32;
      std::uint32_t w = 0;
      for (std::size_t i = 0; i < n; ++i) w |= static_cast<std::uint32_t>(s[x0 + i] > t) << i;
      d[x0 >> 5] = w;
    }
  }
  return Status::ok();
}

Status unpack_bits(const BitImage& src, ImageView dst) {
  LXG_TRY(check_view(dst, "unpack_bits: bad destination image"));
  if (dst.width != src.width || dst.height != src.height)
    return Status(StatusCode::kInvalidArgument, "unpack_bits: size mismatch");
  for (std::size_t y = 0; y < src.height; ++y) {
    const std::uint32_t* s = src.row(y);
    std::uint8_t* d = dst.row(y);
    for (std::size_t x = 0; x < src.width; ++x)
      d[x] = static_cast<std::uint8_t>(0u - ((s[x >> 5] >> (x & 31)) & 1u));
  }
  return Status::ok();
}

}  // namespace lxg
