// Helpers for the image-kernel tests: owned test images, golden-file loading, and plain
// reference implementations written straight from REFERENCE.md section 3 (slow, obvious, and
// independent of the optimised kernels they check).
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/component.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/image.h"
#include "tests/golden.h"

namespace lxg::testing {

// An owned 8-bit image with a stride wider than its width (so kernels that ignore the stride fail).
struct TestImage {
  int width = 0, height = 0;
  std::size_t stride = 0;
  std::vector<std::uint8_t> buf;

  TestImage() = default;
  TestImage(int w, int h, std::uint8_t fill = 0)
      : width(w), height(h), stride(static_cast<std::size_t>(w) + 3),
        buf(stride * static_cast<std::size_t>(h) + 3, 0xA5) {
    for (int y = 0; y < h; ++y) std::fill_n(row(y), w, fill);
  }
  explicit TestImage(const golden::Image& g) : TestImage(g.width, g.height) {
    for (int y = 0; y < height; ++y)
      std::copy_n(g.pixels.begin() + static_cast<std::ptrdiff_t>(y) * width, width, row(y));
  }
  std::uint8_t* row(int y) { return buf.data() + static_cast<std::size_t>(y) * stride; }
  const std::uint8_t* row(int y) const { return buf.data() + static_cast<std::size_t>(y) * stride; }
  std::uint8_t& at(int x, int y) { return row(y)[x]; }
  std::uint8_t at(int x, int y) const { return row(y)[x]; }
  ImageView view() {
    return ImageView{buf.data(), static_cast<std::uint16_t>(width), static_cast<std::uint16_t>(height), stride};
  }
  ConstImageView cview() const {
    return ConstImageView(buf.data(), static_cast<std::uint16_t>(width), static_cast<std::uint16_t>(height), stride);
  }
};

// A bit image as 0/255 bytes.
inline TestImage from_bits(const BitImage& b) {
  TestImage out(b.width, b.height, 0x5A);
  if (!unpack_bits(b, out.view()).is_ok()) return TestImage();
  return out;
}

// Pixels that differ (sizes must match; a size mismatch counts every pixel).
inline int count_diff(const TestImage& a, const TestImage& b) {
  if (a.width != b.width || a.height != b.height) return a.width * a.height + 1;
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) n += a.at(x, y) != b.at(x, y);
  return n;
}

inline std::vector<golden::Case> load_golden(const std::string& name) {
  std::vector<golden::Case> cases;
  std::string error;
  if (!golden::load("tests/data/golden/" + name, &cases, &error)) cases.clear();
  return cases;
}

inline TestImage random_image(std::mt19937& rng, int w, int h, int mode) {
  TestImage im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned r = rng();
      switch (mode) {
        case 0: im.at(x, y) = static_cast<std::uint8_t>(r); break;               // noise
        case 1: im.at(x, y) = r % 40 == 0 ? 34 * (1 + r % 3) : 0; break;       // sparse
        case 2: im.at(x, y) = r % 3 == 0 ? 255 : 0; break;                     // binary
        default: im.at(x, y) = (x == 0 || y == 0 || x == w - 1 || y == h - 1) && r % 2 ? 200 : 0;  // border
      }
    }
  return im;
}

// ---- naive references ---------------------------------------------------------------------
inline TestImage naive_gaussian(const TestImage& s) {
  const int w = s.width, h = s.height;
  std::vector<std::uint32_t> hs(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint32_t a = 0;
      for (int j = 0; j < 11; ++j) a += kGaussianKernel[j] * s.at(reflect101(x + j - 5, w), y);
      hs[static_cast<std::size_t>(y) * w + x] = a;
    }
  TestImage o(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint32_t a = 0;
      for (int i = 0; i < 11; ++i) a += kGaussianKernel[i] * hs[static_cast<std::size_t>(reflect101(y + i - 5, h)) * w + x];
      o.at(x, y) = static_cast<std::uint8_t>((a + 32768) >> 16);
    }
  return o;
}

inline TestImage naive_dilate(const TestImage& s, int n) {
  TestImage o(s.width, s.height);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      std::uint8_t m = 0;
      for (int yy = std::max(0, y - n); yy <= std::min(s.height - 1, y + n); ++yy)
        for (int xx = std::max(0, x - n); xx <= std::min(s.width - 1, x + n); ++xx) m = std::max(m, s.at(xx, yy));
      o.at(x, y) = m;
    }
  return o;
}

// Pixels of the w x h image padded by one pixel (index (y + 1) * (w + 2) + x + 1) that a
// 4-connected flood from the corner outside reaches without entering `blocked(x, y)`.
template <typename Blocked>
std::vector<char> flood_from_outside(int w, int h, Blocked blocked) {
  const int pw = w + 2, ph = h + 2;
  std::vector<char> reached(static_cast<std::size_t>(pw) * ph, 0);
  std::vector<std::pair<int, int>> stack = {{-1, -1}};
  reached[0] = 1;
  while (!stack.empty()) {
    auto [x, y] = stack.back();
    stack.pop_back();
    const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (auto& dd : d) {
      const int nx = x + dd[0], ny = y + dd[1];
      if (nx < -1 || ny < -1 || nx > w || ny > h || blocked(nx, ny)) continue;
      char& r = reached[static_cast<std::size_t>(ny + 1) * pw + nx + 1];
      if (!r) {
        r = 1;
        stack.push_back({nx, ny});
      }
    }
  }
  return reached;
}

// External components by flood fill, straight from the definitions: 8-connected foreground,
// 4-connected background flooded from outside the image; a component is external when one of
// its pixels is 4-adjacent to that outside background (or to the border); its area counts the
// 2 x 2 windows of the component with its holes filled (everything the outside flood of its own
// complement does not reach). Reverse raster order of first pixels, as OpenCV.
inline std::vector<golden::Comp> naive_components(const TestImage& s) {
  const int w = s.width, h = s.height;
  auto fg = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && s.at(x, y) != 0; };
  std::vector<int> label(static_cast<std::size_t>(w) * h, -1);
  auto idx = [w](int x, int y) { return static_cast<std::size_t>(y) * w + x; };
  const int pw = w + 2;
  const std::vector<char> outside = flood_from_outside(w, h, fg);
  std::vector<golden::Comp> comps;
  int next = 0;
  for (int y0 = 0; y0 < h; ++y0)
    for (int x0 = 0; x0 < w; ++x0) {
      if (!fg(x0, y0) || label[idx(x0, y0)] >= 0) continue;
      const int id = next++;
      std::vector<std::pair<int, int>> pix, st = {{x0, y0}};
      label[idx(x0, y0)] = id;
      bool external = false;
      while (!st.empty()) {
        auto [x, y] = st.back();
        st.pop_back();
        pix.push_back({x, y});
        const int d4[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (auto& dd : d4)
          if (outside[static_cast<std::size_t>(y + dd[1] + 1) * pw + x + dd[0] + 1]) external = true;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (fg(x + dx, y + dy) && label[idx(x + dx, y + dy)] < 0) {
              label[idx(x + dx, y + dy)] = id;
              st.push_back({x + dx, y + dy});
            }
      }
      if (!external) continue;
      // The complement of this component flooded (4-connected) from outside: the rest is filled.
      auto mine = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && label[idx(x, y)] == id; };
      const std::vector<char> reach = flood_from_outside(w, h, mine);
      auto filled = [&](int x, int y) { return !reach[static_cast<std::size_t>(y + 1) * pw + x + 1]; };
      golden::Comp c;
      int xmin = w, xmax = -1, ymin = h, ymax = -1;
      for (auto [x, y] : pix) {
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
      c.x = static_cast<std::uint16_t>(xmin);
      c.y = static_cast<std::uint16_t>(ymin);
      c.w = static_cast<std::uint16_t>(xmax - xmin + 1);
      c.h = static_cast<std::uint16_t>(ymax - ymin + 1);
      c.pixels = static_cast<std::uint32_t>(pix.size());
      for (int y = 0; y + 1 < h; ++y)
        for (int x = 0; x + 1 < w; ++x) {
          const int in = filled(x, y) + filled(x + 1, y) + filled(x, y + 1) + filled(x + 1, y + 1);
          c.area_x2 += in == 4 ? 2 : in == 3 ? 1 : 0;
        }
      comps.push_back(c);
    }
  std::reverse(comps.begin(), comps.end());
  return comps;
}

}  // namespace lxg::testing
