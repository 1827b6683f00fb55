#include "lxguard/image/dilate.h"

#include <cstring>

namespace lxg {
namespace {

inline std::uint8_t max_of(std::uint8_t a, std::uint8_t b) { return a > b ? a : b; }

// Column pass of van Herk / Gil-Werman, one whole row of `count` elements at a time. Rows are
// indexed in the image padded by `radius` zero rows at each end (padded row i = image row
// i - radius); blocks of L = 2 radius + 1 padded rows start at multiples of L. For output row y
// (padded rows y .. y + L - 1) the max is suffix(y) | prefix(y + L - 1): the two partial blocks
// the window straddles. Zero rows are the identity of both max and OR, so "outside never
// contributes" holds. `combine(acc, row)` folds a row into acc; dst must not alias src.
template <typename T, typename Combine>
void column_pass(const T* src, std::size_t src_stride, T* dst, std::size_t dst_stride,
                 std::size_t count, int height, int radius, T* run, Combine combine) {
  const int len = 2 * radius + 1;
  const int padded = height + 2 * radius;
  auto in = [&](int i) -> const T* {
    const int y = i - radius;
    return y >= 0 && y < height ? src + static_cast<std::size_t>(y) * src_stride : nullptr;
  };
  auto fold = [&](T* acc, int i, bool reset) {
    const T* r = in(i);
    if (reset) {
      if (r) std::memcpy(acc, r, count * sizeof(T));
      else std::memset(acc, 0, count * sizeof(T));
    } else if (r) {
      combine(acc, r);
    }
  };
  // Suffix maxima, written straight into dst for the rows that have an output. (Block
  // positions are counted, not divided: the board has no divide instruction worth using.)
  int pos = (padded - 1) % len;  // position of row i inside its block
  for (int i = padded - 1; i >= 0; --i, pos = pos == 0 ? len - 1 : pos - 1) {
    fold(run, i, pos == len - 1 || i == padded - 1);
    if (i < height) std::memcpy(dst + static_cast<std::size_t>(i) * dst_stride, run, count * sizeof(T));
  }
  // Prefix maxima, folded into the output row that ends at padded row i.
  pos = 0;
  for (int i = 0; i < padded; ++i, pos = pos == len - 1 ? 0 : pos + 1) {
    fold(run, i, pos == 0);
    const int y = i - (len - 1);
    if (y >= 0) combine(dst + static_cast<std::size_t>(y) * dst_stride, run);
  }
}

// Row pass on one row of 8-bit pixels: out[x] = max(src[x - r .. x + r] inside the row).
void row_pass(const std::uint8_t* s, std::uint8_t* out, int width, int radius,
              DilateScratch* scratch) {
  const int len = 2 * radius + 1;
  const int padded = width + 2 * radius;
  std::uint8_t* prefix = scratch->prefix;
  std::uint8_t* suffix = scratch->suffix;
  auto e = [&](int i) -> std::uint8_t {
    const int x = i - radius;
    return x >= 0 && x < width ? s[x] : 0;
  };
  for (int i = 0; i < padded; ++i)
    prefix[i] = i % len == 0 ? e(i) : max_of(prefix[i - 1], e(i));
  for (int i = padded - 1; i >= 0; --i)
    suffix[i] = (i % len == len - 1 || i == padded - 1) ? e(i) : max_of(suffix[i + 1], e(i));
  for (int x = 0; x < width; ++x) out[x] = max_of(suffix[x], prefix[x + len - 1]);
}

int clamp_radius(unsigned n, int size) {
  return n < static_cast<unsigned>(size) ? static_cast<int>(n) : size - 1;
}

}  // namespace

Status dilate(ConstImageView src, ImageView dst, unsigned n, DilateScratch* scratch) {
  LXG_TRY(check_view(src, "dilate: bad source image"));
  LXG_TRY(check_view(dst, "dilate: bad destination image"));
  if (dst.width != src.width || dst.height != src.height)
    return Status(StatusCode::kInvalidArgument, "dilate: source and destination sizes differ");
  if (scratch == nullptr) return Status(StatusCode::kInvalidArgument, "dilate: no scratch");
  const int width = src.width, height = src.height;
  // A window wider than the image covers it all: the radius beyond size - 1 changes nothing.
  const int rx = clamp_radius(n, width), ry = clamp_radius(n, height);
  std::uint8_t* rows = scratch->rows;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* s = src.row(static_cast<std::size_t>(y));
    std::uint8_t* r = rows + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
    if (rx == 0) std::memcpy(r, s, static_cast<std::size_t>(width));
    else row_pass(s, r, width, rx, scratch);
  }
  column_pass<std::uint8_t>(rows, static_cast<std::size_t>(width), dst.data, dst.stride,
                            static_cast<std::size_t>(width), height, ry, scratch->prefix,
                            [width](std::uint8_t* acc, const std::uint8_t* r) {
                              for (int x = 0; x < width; ++x) acc[x] = max_of(acc[x], r[x]);
                            });
  return Status::ok();
}

Status dilate_bits(const BitImage& src, BitImage* dst, unsigned n, BitDilateScratch* scratch) {
  if (src.width == 0 || src.height == 0 || src.width > kMaxImageWidth ||
      src.height > kMaxImageHeight)
    return Status(StatusCode::kInvalidArgument, "dilate_bits: bad source image");
  if (dst == nullptr || scratch == nullptr)
    return Status(StatusCode::kInvalidArgument, "dilate_bits: no destination or scratch");
  const int width = src.width, height = src.height;
  const int rx = clamp_radius(n, width), ry = clamp_radius(n, height);
  const std::size_t nwords = bit_words_per_row(static_cast<std::size_t>(width));
  BitImage& rows = scratch->rows;
  LXG_TRY(bit_image_reset(&rows, src.width, src.height));
  int y0 = height, y1 = -1;  // the rows with any bit
  for (int y = 0; y < height; ++y) {
    std::uint32_t* out = rows.row(static_cast<std::size_t>(y));
    for_each_bit_run(src.row(static_cast<std::size_t>(y)), static_cast<std::size_t>(width),
                     [&](std::size_t x0, std::size_t x1) {
                       if (y0 > y) y0 = y;
                       y1 = y;
                       const std::size_t a = x0 > static_cast<std::size_t>(rx) ? x0 - static_cast<std::size_t>(rx) : 0;
                       const std::size_t b = x1 + static_cast<std::size_t>(rx) < static_cast<std::size_t>(width)
                                                 ? x1 + static_cast<std::size_t>(rx)
                                                 : static_cast<std::size_t>(width) - 1;
                       bit_row_set_range(out, a, b);
                     });
  }
  // Only rows within ry of a set row can be set (a foreground image is mostly empty): the column
  // pass runs over that band alone, whose outside rows are zero like the padding it assumes;
  // within the band a radius past its height changes nothing. The rest is cleared.
  LXG_TRY(bit_image_reset(dst, src.width, src.height));
  if (y1 < 0) return Status::ok();
  const int a = y0 > ry ? y0 - ry : 0;
  const int b = y1 + ry < height ? y1 + ry : height - 1;
  const int band = b - a + 1;
  column_pass<std::uint32_t>(&rows.words[a][0], kBitWordsPerRow, &dst->words[a][0],
                             kBitWordsPerRow, nwords, band, ry < band ? ry : band - 1, scratch->run,
                             [nwords](std::uint32_t* acc, const std::uint32_t* r) {
                               for (std::size_t w = 0; w < nwords; ++w) acc[w] |= r[w];
                             });
  return Status::ok();
}

}  // namespace lxg
