#include <catch2/catch.hpp>

#include <random>

#include "lxguard/image/imageops.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::count_diff;
using lxg::testing::from_bits;
using lxg::testing::TestImage;

namespace {
GaussianScratch g_scratch;
BitImage g_bits, g_mask;

// The OpenCV sequence, from the plain kernels.
TestImage composed(const TestImage& raw, const TestImage& bg_smoothed, std::uint8_t t) {
  TestImage d = lxg::testing::naive_gaussian(raw);
  REQUIRE(absdiff(d.cview(), bg_smoothed.cview(), d.view()).is_ok());
  REQUIRE(threshold(d.cview(), t, d.view()).is_ok());
  return d;
}
}  // namespace

TEST_CASE("imageops: absdiff and threshold by hand") {
  TestImage a(3, 1), b(3, 1), d(3, 1);
  a.at(0, 0) = 10, a.at(1, 0) = 200, a.at(2, 0) = 0;
  b.at(0, 0) = 30, b.at(1, 0) = 55, b.at(2, 0) = 255;
  REQUIRE(absdiff(a.cview(), b.cview(), d.view()).is_ok());
  CHECK(d.at(0, 0) == 20);
  CHECK(d.at(1, 0) == 145);
  CHECK(d.at(2, 0) == 255);
  REQUIRE(absdiff(b.cview(), a.cview(), b.view()).is_ok());  // in place, symmetric
  CHECK(count_diff(b, d) == 0);

  TestImage s(4, 1), t(4, 1);
  s.at(0, 0) = 9, s.at(1, 0) = 10, s.at(2, 0) = 11, s.at(3, 0) = 255;
  REQUIRE(threshold(s.cview(), 10, t.view()).is_ok());
  CHECK(t.at(0, 0) == 0);
  CHECK(t.at(1, 0) == 0);  // strictly greater
  CHECK(t.at(2, 0) == 255);
  CHECK(t.at(3, 0) == 255);
  REQUIRE(threshold(s.cview(), 255, t.view()).is_ok());
  CHECK(t.at(3, 0) == 0);  // nothing exceeds 255
  REQUIRE(threshold(s.cview(), 0, t.view()).is_ok());
  CHECK(t.at(0, 0) == 255);
  TestImage u(4, 1);
  u.at(0, 0) = 10, u.at(1, 0) = 200, u.at(2, 0) = 0, u.at(3, 0) = 105;
  REQUIRE(absdiff_threshold(s.cview(), u.cview(), 150, t.view()).is_ok());
  CHECK(t.at(0, 0) == 0);    // |9 - 10| = 1
  CHECK(t.at(1, 0) == 255);  // |10 - 200| = 190
  CHECK(t.at(2, 0) == 0);    // |11 - 0| = 11
  CHECK(t.at(3, 0) == 0);    // |255 - 105| = 150, not > 150
}

TEST_CASE("imageops: threshold_bits and pack/unpack agree with the byte forms") {
  std::mt19937 rng(3);
  for (int it = 0; it < 50; ++it) {
    const int w = 1 + static_cast<int>(rng() % 100), h = 1 + static_cast<int>(rng() % 20);
    const TestImage s = lxg::testing::random_image(rng, w, h, 0);
    const std::uint8_t t = static_cast<std::uint8_t>(rng());
    TestImage want(w, h);
    REQUIRE(threshold(s.cview(), t, want.view()).is_ok());
    REQUIRE(threshold_bits(s.cview(), t, &g_bits).is_ok());
    CHECK(count_diff(from_bits(g_bits), want) == 0);
    REQUIRE(pack_bits(want.cview(), &g_bits).is_ok());
    CHECK(count_diff(from_bits(g_bits), want) == 0);
    // Invariant: bits past the width are clear.
    const std::size_t last = bit_words_per_row(static_cast<std::size_t>(w)) - 1;
    for (int y = 0; y < h; ++y) CHECK((g_bits.words[y][last] & ~bit_row_tail_mask(static_cast<std::size_t>(w), last)) == 0u);
  }
}

TEST_CASE("imageops: fused Gaussian + absdiff + threshold equals the composition") {
  std::mt19937 rng(4);
  for (int it = 0; it < 200; ++it) {
    const int w = 1 + static_cast<int>(rng() % (it % 8 == 0 ? 256 : 45));
    const int h = 1 + static_cast<int>(rng() % (it % 8 == 1 ? 256 : 45));
    const TestImage raw = lxg::testing::random_image(rng, w, h, it % 4);
    const TestImage bg = lxg::testing::naive_gaussian(lxg::testing::random_image(rng, w, h, (it + 1) % 4));
    const std::uint8_t t = static_cast<std::uint8_t>(it % 5 == 0 ? rng() : rng() % 20);
    INFO(w << "x" << h << " t " << int(t));
    const TestImage want = composed(raw, bg, t);
    TestImage got(w, h, 0x33);
    REQUIRE(gaussian_absdiff_threshold(raw.cview(), bg.cview(), t, got.view(), &g_scratch).is_ok());
    CHECK(count_diff(got, want) == 0);
    REQUIRE(threshold_bits(bg.cview(), t, &g_mask).is_ok());
    REQUIRE(gaussian_absdiff_threshold_bits(raw.cview(), bg.cview(), g_mask, t, &g_bits, &g_scratch).is_ok());
    CHECK(count_diff(from_bits(g_bits), want) == 0);
    // Over the raw frame itself.
    TestImage in_place = raw;
    REQUIRE(gaussian_absdiff_threshold(in_place.cview(), bg.cview(), t, in_place.view(), &g_scratch).is_ok());
    CHECK(count_diff(in_place, want) == 0);
  }
}

TEST_CASE("imageops: the fused forms where the frame is empty give background > t") {
  TestImage raw(40, 30), bg(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) bg.at(x, y) = static_cast<std::uint8_t>((x * 7 + y * 3) % 20);
  raw.at(20, 15) = 255;  // one lit pixel: only its 11 x 11 neighbourhood is computed
  TestImage got(40, 30);
  REQUIRE(gaussian_absdiff_threshold(raw.cview(), bg.cview(), 9, got.view(), &g_scratch).is_ok());
  CHECK(count_diff(got, composed(raw, bg, 9)) == 0);
  int above = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      if (x < 14 || x > 26 || y < 9 || y > 21) {
        above += bg.at(x, y) > 9;
        CHECK(got.at(x, y) == (bg.at(x, y) > 9 ? 255 : 0));
      }
  CHECK(above > 100);
}

TEST_CASE("imageops: bad arguments") {
  TestImage a(8, 8), b(8, 9), c(8, 8);
  CHECK(absdiff(a.cview(), b.cview(), c.view()).code() == StatusCode::kInvalidArgument);
  CHECK(absdiff(a.cview(), c.cview(), b.view()).code() == StatusCode::kInvalidArgument);
  CHECK(threshold(a.cview(), 1, b.view()).code() == StatusCode::kInvalidArgument);
  CHECK(absdiff_threshold(a.cview(), b.cview(), 1, c.view()).code() == StatusCode::kInvalidArgument);
  CHECK(gaussian_absdiff_threshold(a.cview(), b.cview(), 1, c.view(), &g_scratch).code() == StatusCode::kInvalidArgument);
  REQUIRE(threshold_bits(b.cview(), 1, &g_mask).is_ok());
  CHECK(gaussian_absdiff_threshold_bits(a.cview(), c.cview(), g_mask, 1, &g_bits, &g_scratch).code() ==
        StatusCode::kInvalidArgument);  // mask of another size
  REQUIRE(threshold_bits(c.cview(), 1, &g_mask).is_ok());
  CHECK(gaussian_absdiff_threshold_bits(a.cview(), c.cview(), g_mask, 1, nullptr, &g_scratch).code() ==
        StatusCode::kInvalidArgument);
  CHECK(gaussian_absdiff_threshold_bits(a.cview(), c.cview(), g_mask, 1, &g_bits, nullptr).code() ==
        StatusCode::kInvalidArgument);
}

TEST_CASE("imageops: golden OpenCV absdiff and threshold") {
  const auto ad = lxg::testing::load_golden("absdiff.gold");
  REQUIRE(ad.size() >= 3);
  for (const auto& c : ad) {
    INFO(c.name);
    REQUIRE(c.images.size() == 3);
    const TestImage a(c.images[0]), b(c.images[1]);
    TestImage d(a.width, a.height);
    REQUIRE(absdiff(a.cview(), b.cview(), d.view()).is_ok());
    CHECK(count_diff(d, TestImage(c.images[2])) == 0);
  }
  const auto th = lxg::testing::load_golden("threshold.gold");
  REQUIRE(th.size() >= 8);
  for (const auto& c : th) {
    INFO(c.name);
    REQUIRE(c.images.size() == 2);
    REQUIRE(c.params.size() == 1);
    const TestImage s(c.images[0]);
    TestImage d(s.width, s.height);
    REQUIRE(threshold(s.cview(), static_cast<std::uint8_t>(c.params[0]), d.view()).is_ok());
    CHECK(count_diff(d, TestImage(c.images[1])) == 0);
    REQUIRE(threshold_bits(s.cview(), static_cast<std::uint8_t>(c.params[0]), &g_bits).is_ok());
    CHECK(count_diff(from_bits(g_bits), TestImage(c.images[1])) == 0);
  }
}
