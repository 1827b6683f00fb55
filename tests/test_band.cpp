// Band threshold (band.h): the dense and fused forms against a plain reference, and the band
// [b - t, b + t] against the paper's absdiff + threshold, bit for bit, at every threshold.
#include <catch2/catch.hpp>

#include <random>

#include "lxguard/image/band.h"
#include "lxguard/image/imageops.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::count_diff;
using lxg::testing::TestImage;

namespace {
GaussianScratch g_scratch;
BitImage g_bits, g_mask;

TestImage from_bits(const BitImage& b) {
  TestImage out(b.width, b.height);
  REQUIRE(unpack_bits(b, out.view()).is_ok());
  return out;
}

// Straight from the definition: 255 where v < lo or v > hi.
TestImage naive_band(const TestImage& v, const TestImage& lo, const TestImage& hi) {
  TestImage o(v.width, v.height);
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x)
      o.at(x, y) = (v.at(x, y) < lo.at(x, y) || v.at(x, y) > hi.at(x, y)) ? 255 : 0;
  return o;
}

TestImage mask_nonzero(const TestImage& lo) {
  TestImage m(lo.width, lo.height);
  for (int y = 0; y < lo.height; ++y)
    for (int x = 0; x < lo.width; ++x) m.at(x, y) = lo.at(x, y) ? 255 : 0;
  return m;
}

// A random band around b: lower <= b <= upper, clipped, sometimes touching 0 and 255.
void random_band(std::mt19937& rng, const TestImage& b, TestImage* lo, TestImage* hi) {
  *lo = TestImage(b.width, b.height);
  *hi = TestImage(b.width, b.height);
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      const int d = static_cast<int>(rng() % 40), u = static_cast<int>(rng() % 40);
      lo->at(x, y) = static_cast<std::uint8_t>(std::max(0, b.at(x, y) - d));
      hi->at(x, y) = static_cast<std::uint8_t>(std::min(255, b.at(x, y) + u));
    }
}
}  // namespace

TEST_CASE("band: dense and fused forms equal the definition at odd sizes") {
  std::mt19937 rng(8);
  for (int it = 0; it < 150; ++it) {
    const int w = 1 + static_cast<int>(rng() % (it % 7 == 0 ? 256 : 50));
    const int h = 1 + static_cast<int>(rng() % (it % 7 == 1 ? 256 : 50));
    INFO(w << "x" << h);
    const TestImage raw = lxg::testing::random_image(rng, w, h, it % 4);
    const TestImage bg = lxg::testing::naive_gaussian(lxg::testing::random_image(rng, w, h, (it + 1) % 4));
    TestImage lo, hi;
    random_band(rng, bg, &lo, &hi);
    const TestImage smoothed = lxg::testing::naive_gaussian(raw);
    const TestImage want = naive_band(smoothed, lo, hi);
    REQUIRE(band_bits(smoothed.cview(), lo.cview(), hi.cview(), &g_bits).is_ok());
    CHECK(count_diff(from_bits(g_bits), want) == 0);
    REQUIRE(pack_bits(mask_nonzero(lo).cview(), &g_mask).is_ok());
    REQUIRE(gaussian_band_bits(raw.cview(), lo.cview(), hi.cview(), g_mask, &g_bits, &g_scratch).is_ok());
    CHECK(count_diff(from_bits(g_bits), want) == 0);
  }
}

TEST_CASE("band: [b - t, b + t] clipped is the paper's absdiff + threshold, bit for bit") {
  std::mt19937 rng(9);
  for (int t = 0; t <= 254; ++t) {
    const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 40);
    const TestImage raw = lxg::testing::random_image(rng, w, h, t % 4);
    // Backgrounds with values at both ends, where clipping matters.
    TestImage bg = lxg::testing::random_image(rng, w, h, 0);
    for (int y = 0; y < h; ++y) bg.at(0, y) = y % 2 ? 255 : 0;
    TestImage lo(w, h), hi(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        lo.at(x, y) = static_cast<std::uint8_t>(std::max(0, bg.at(x, y) - t));
        hi.at(x, y) = static_cast<std::uint8_t>(std::min(255, bg.at(x, y) + t));
      }
    TestImage want = lxg::testing::naive_gaussian(raw);
    REQUIRE(absdiff_threshold(want.cview(), bg.cview(), static_cast<std::uint8_t>(t), want.view()).is_ok());
    REQUIRE(pack_bits(mask_nonzero(lo).cview(), &g_mask).is_ok());
    REQUIRE(gaussian_band_bits(raw.cview(), lo.cview(), hi.cview(), g_mask, &g_bits, &g_scratch).is_ok());
    INFO("t " << t);
    CHECK(count_diff(from_bits(g_bits), want) == 0);
    // Where the frame is empty the mask is the answer: lower > 0 is background > t.
    REQUIRE(threshold_bits(bg.cview(), static_cast<std::uint8_t>(t), &g_bits).is_ok());
    CHECK(count_diff(from_bits(g_bits), from_bits(g_mask)) == 0);
  }
}

TEST_CASE("band: bad arguments") {
  TestImage a(8, 8), b(8, 9), c(8, 8);
  CHECK(band_bits(a.cview(), b.cview(), c.cview(), &g_bits).code() == StatusCode::kInvalidArgument);
  CHECK(band_bits(a.cview(), c.cview(), b.cview(), &g_bits).code() == StatusCode::kInvalidArgument);
  CHECK(band_bits(a.cview(), c.cview(), c.cview(), nullptr).code() == StatusCode::kOutOfRange);
  REQUIRE(pack_bits(b.cview(), &g_mask).is_ok());
  CHECK(gaussian_band_bits(a.cview(), c.cview(), c.cview(), g_mask, &g_bits, &g_scratch).code() ==
        StatusCode::kInvalidArgument);  // mask of another size
  REQUIRE(pack_bits(c.cview(), &g_mask).is_ok());
  CHECK(gaussian_band_bits(a.cview(), c.cview(), c.cview(), g_mask, nullptr, &g_scratch).code() ==
        StatusCode::kInvalidArgument);
  CHECK(gaussian_band_bits(a.cview(), c.cview(), c.cview(), g_mask, &g_bits, nullptr).code() ==
        StatusCode::kInvalidArgument);
}
