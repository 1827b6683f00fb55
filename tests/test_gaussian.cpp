#include <catch2/catch.hpp>

#include <random>

#include "lxguard/image/gaussian.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::count_diff;
using lxg::testing::TestImage;

namespace {
GaussianScratch g_scratch;

TestImage smooth(const TestImage& src) {
  TestImage out(src.width, src.height, 0x5A);
  REQUIRE(gaussian11(src.cview(), out.view(), &g_scratch).is_ok());
  return out;
}
}  // namespace

TEST_CASE("gaussian: kernel and reflection facts the exact path rests on") {
  int sum = 0;
  for (auto k : kGaussianKernel) sum += k;
  CHECK(sum == 256);
  CHECK(reflect101(-1, 10) == 1);
  CHECK(reflect101(-5, 10) == 5);
  CHECK(reflect101(10, 10) == 8);
  CHECK(reflect101(14, 10) == 4);
  CHECK(reflect101(-3, 2) == 1);   // -3 -> 3 -> 2*(2-1)-3 = -1 -> 1
  CHECK(reflect101(5, 3) == 1);    // 5 -> -1 -> 1
  CHECK(reflect101(-7, 1) == 0);
  for (int n = 1; n < 12; ++n)
    for (int p = -15; p < n + 15; ++p) {
      const int r = reflect101(p, n);
      CHECK((r >= 0 && r < n));
    }
}

TEST_CASE("gaussian: hand-worked impulse response") {
  TestImage src(21, 21);
  src.at(10, 10) = 255;
  const TestImage out = smooth(src);
  // V = 255 * K[i] * K[j]; dst = (V + 32768) >> 16.
  for (int dy = -5; dy <= 5; ++dy)
    for (int dx = -5; dx <= 5; ++dx) {
      const std::uint32_t v = 255u * kGaussianKernel[dy + 5] * kGaussianKernel[dx + 5];
      CHECK(out.at(10 + dx, 10 + dy) == (v + 32768) >> 16);
    }
  CHECK(out.at(10, 10) == 11);  // 255 * 52 * 52 = 689520 -> 10.52 -> 11
  CHECK(out.at(4, 10) == 0);    // outside the 11 x 11 support
  CHECK(out.at(0, 0) == 0);
}

TEST_CASE("gaussian: flat images, 1x1 and size-1 dimensions") {
  for (int v : {0, 1, 34, 128, 255}) {
    TestImage flat(13, 7, static_cast<std::uint8_t>(v));
    CHECK(count_diff(smooth(flat), flat) == 0);  // weights sum to 256: flat stays flat
  }
  TestImage one(1, 1, 77);
  CHECK(smooth(one).at(0, 0) == 77);
  // A 1-pixel-high image only smooths horizontally (vertical kernel [256]).
  TestImage row(9, 1);
  row.at(4, 0) = 200;
  const TestImage r = smooth(row);
  for (int x = 0; x < 9; ++x) {
    std::uint32_t h = 0;
    for (int j = 0; j < 11; ++j) h += kGaussianKernel[j] * row.at(reflect101(x + j - 5, 9), 0);
    CHECK(r.at(x, 0) == (h * 256 + 32768) >> 16);
  }
}

TEST_CASE("gaussian: matches the naive two-pass formula at odd sizes and contents") {
  std::mt19937 rng(11);
  for (int it = 0; it < 300; ++it) {
    const int w = 1 + static_cast<int>(rng() % (it % 10 == 0 ? 256 : 30));
    const int h = 1 + static_cast<int>(rng() % (it % 10 == 1 ? 256 : 30));
    const TestImage src = lxg::testing::random_image(rng, w, h, it % 4);
    INFO(w << "x" << h << " mode " << it % 4);
    CHECK(count_diff(smooth(src), lxg::testing::naive_gaussian(src)) == 0);
  }
}

TEST_CASE("gaussian: in place gives the same result") {
  std::mt19937 rng(12);
  for (int it = 0; it < 30; ++it) {
    TestImage img = lxg::testing::random_image(rng, 1 + static_cast<int>(rng() % 70), 1 + static_cast<int>(rng() % 70), it % 4);
    const TestImage want = lxg::testing::naive_gaussian(img);
    REQUIRE(gaussian11(img.cview(), img.view(), &g_scratch).is_ok());
    CHECK(count_diff(img, want) == 0);
  }
}

TEST_CASE("gaussian: bad arguments") {
  TestImage a(10, 10), b(10, 11);
  CHECK(gaussian11(a.cview(), b.view(), &g_scratch).code() == StatusCode::kInvalidArgument);
  CHECK(gaussian11(a.cview(), a.view(), nullptr).code() == StatusCode::kInvalidArgument);
  CHECK_FALSE(gaussian11(ConstImageView(), a.view(), &g_scratch).is_ok());
  ImageView narrow = a.view();
  narrow.stride = 5;  // stride < width
  CHECK_FALSE(gaussian11(a.cview(), narrow, &g_scratch).is_ok());
  std::vector<std::uint8_t> big((kMaxImageWidth + 1) * 2);
  const ConstImageView too_wide(big.data(), static_cast<std::uint16_t>(kMaxImageWidth + 1), 2, kMaxImageWidth + 1);
  CHECK_FALSE(gaussian11(too_wide, ImageView{big.data(), static_cast<std::uint16_t>(kMaxImageWidth + 1), 2, kMaxImageWidth + 1}, &g_scratch).is_ok());
}

TEST_CASE("gaussian: golden OpenCV outputs, zero differing pixels") {
  const auto cases = lxg::testing::load_golden("gaussian.gold");
  REQUIRE(cases.size() >= 20);
  for (const auto& c : cases) {
    INFO(c.name);
    REQUIRE(c.images.size() == 2);
    CHECK(count_diff(smooth(TestImage(c.images[0])), TestImage(c.images[1])) == 0);
  }
}
