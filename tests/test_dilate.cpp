#include <catch2/catch.hpp>

#include <random>

#include "lxguard/image/dilate.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::count_diff;
using lxg::testing::TestImage;

namespace {
DilateScratch g_scratch;
BitDilateScratch g_bit_scratch;
BitImage g_in, g_out;

TestImage dil(const TestImage& s, unsigned n) {
  TestImage out(s.width, s.height, 0x5A);
  REQUIRE(dilate(s.cview(), out.view(), n, &g_scratch).is_ok());
  return out;
}
TestImage dil_bits(const TestImage& s, unsigned n) {
  REQUIRE(pack_bits(s.cview(), &g_in).is_ok());
  REQUIRE(dilate_bits(g_in, &g_out, n, &g_bit_scratch).is_ok());
  TestImage out(s.width, s.height);
  REQUIRE(unpack_bits(g_out, out.view()).is_ok());
  return out;
}
TestImage nonzero_to_255(const TestImage& s) {
  TestImage o = s;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) o.at(x, y) = s.at(x, y) ? 255 : 0;
  return o;
}
}  // namespace

TEST_CASE("dilate: one pixel grows to a clipped (2n+1) square") {
  TestImage s(9, 7);
  s.at(1, 5) = 200;
  const TestImage d = dil(s, 2);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) CHECK(d.at(x, y) == ((x <= 3 && y >= 3) ? 200 : 0));
  CHECK(count_diff(dil(s, 0), s) == 0);        // n = 0 copies
  CHECK(count_diff(dil(s, 1000), TestImage(9, 7, 200)) == 0);  // covers everything
}

TEST_CASE("dilate: matches the naive clipped-window max at odd sizes, n 0..20") {
  std::mt19937 rng(21);
  for (int it = 0; it < 250; ++it) {
    const int w = 1 + static_cast<int>(rng() % (it % 10 == 0 ? 200 : 35));
    const int h = 1 + static_cast<int>(rng() % (it % 10 == 1 ? 200 : 35));
    const unsigned n = rng() % 21;
    const TestImage s = lxg::testing::random_image(rng, w, h, it % 4);
    INFO(w << "x" << h << " n " << n);
    const TestImage want = lxg::testing::naive_dilate(s, static_cast<int>(n));
    CHECK(count_diff(dil(s, n), want) == 0);
    CHECK(count_diff(dil_bits(s, n), nonzero_to_255(want)) == 0);
  }
}

TEST_CASE("dilate: in place, monotone in n, extensive, and n iterations compose") {
  std::mt19937 rng(22);
  for (int it = 0; it < 40; ++it) {
    const int w = 1 + static_cast<int>(rng() % 60), h = 1 + static_cast<int>(rng() % 60);
    const TestImage s = lxg::testing::random_image(rng, w, h, 1);
    TestImage prev = s;
    for (unsigned n = 0; n <= 15; ++n) {
      const TestImage d = dil(s, n);
      int shrinks = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) shrinks += d.at(x, y) < prev.at(x, y);
      CHECK(shrinks == 0);  // dilate(n) >= dilate(n-1) >= src
      prev = d;
    }
    const unsigned a = rng() % 8, b = rng() % 8;
    CHECK(count_diff(dil(dil(s, a), b), dil(s, a + b)) == 0);
    TestImage in_place = s;
    REQUIRE(dilate(in_place.cview(), in_place.view(), a, &g_scratch).is_ok());
    CHECK(count_diff(in_place, dil(s, a)) == 0);
    REQUIRE(pack_bits(s.cview(), &g_in).is_ok());
    REQUIRE(dilate_bits(g_in, &g_in, a, &g_bit_scratch).is_ok());
    TestImage bits_in_place(w, h);
    REQUIRE(unpack_bits(g_in, bits_in_place.view()).is_ok());
    CHECK(count_diff(bits_in_place, nonzero_to_255(dil(s, a))) == 0);
  }
}

TEST_CASE("dilate: bad arguments") {
  TestImage a(5, 5), b(5, 6);
  CHECK(dilate(a.cview(), b.view(), 1, &g_scratch).code() == StatusCode::kInvalidArgument);
  CHECK(dilate(a.cview(), a.view(), 1, nullptr).code() == StatusCode::kInvalidArgument);
  BitImage empty;
  CHECK(dilate_bits(empty, &g_out, 1, &g_bit_scratch).code() == StatusCode::kInvalidArgument);
  REQUIRE(pack_bits(a.cview(), &g_in).is_ok());
  CHECK(dilate_bits(g_in, nullptr, 1, &g_bit_scratch).code() == StatusCode::kInvalidArgument);
}

TEST_CASE("dilate: golden OpenCV outputs (n = 0..20), 8-bit and binary forms") {
  const auto cases = lxg::testing::load_golden("dilate.gold");
  REQUIRE(cases.size() >= 60);
  int binary_cases = 0;
  for (const auto& c : cases) {
    INFO(c.name);
    REQUIRE(c.images.size() == 2);
    REQUIRE(c.params.size() == 1);
    const TestImage s(c.images[0]), want(c.images[1]);
    const unsigned n = static_cast<unsigned>(c.params[0]);
    CHECK(count_diff(dil(s, n), want) == 0);
    bool binary = true;
    for (auto p : c.images[0].pixels) binary = binary && (p == 0 || p == 255);
    if (binary) {
      ++binary_cases;
      CHECK(count_diff(dil_bits(s, n), want) == 0);
    }
  }
  CHECK(binary_cases >= 20);
}

TEST_CASE("dilate_bits: sparse images (a band of set rows, or none) equal the naive max, whatever the output held") {
  // dilate_bits runs its column pass over the rows within n of a set row only and clears the
  // rest: the output of a dense image just before must not survive in those rows.
  std::mt19937 rng(5);
  for (int it = 0; it < 300; ++it) {
    const int w = 1 + static_cast<int>(rng() % 160), h = 1 + static_cast<int>(rng() % 160);
    const unsigned n = rng() % 21;
    TestImage s(w, h);
    if (it % 7 != 0) {  // else empty
      const int y0 = static_cast<int>(rng() % static_cast<unsigned>(h));
      const int rows = 1 + static_cast<int>(rng() % 4);
      for (int y = y0; y < y0 + rows && y < h; ++y)
        for (int k = 0; k < 3; ++k) s.at(static_cast<int>(rng() % static_cast<unsigned>(w)), y) = 255;
    }
    INFO(w << "x" << h << " n " << n << " it " << it);
    dil_bits(TestImage(w, h, 255), n);  // leaves a full output behind
    CHECK(count_diff(dil_bits(s, n), nonzero_to_255(lxg::testing::naive_dilate(s, static_cast<int>(n)))) == 0);
  }
}
