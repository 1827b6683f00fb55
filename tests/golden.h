// Golden files: inputs and OpenCV's outputs for every image kernel, written by tools/opencv-ref
// (where OpenCV is installed) and read by the unit tests (everywhere, OpenCV not needed).
// Format: tests/data/golden/README.md. Header-only, host/test code (standard library).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace lxg::golden {

inline constexpr char kMagic[8] = {'L', 'X', 'G', 'G', 'O', 'L', 'D', '1'};

enum class Kind : std::uint8_t {
  kGaussian = 1,   // images: in, out
  kAbsdiff = 2,    // images: a, b, out
  kThreshold = 3,  // params: t; images: in, out
  kDilate = 4,     // params: n; images: in, out
  kContours = 5,   // images: in; components
  kRaster = 6,     // params: x_min, x_max, z_min, z_max, width, height, colour; points; images: out
  kChain = 7,      // params: as raster, then threshold, dilate n, number of background points;
                   // points: background then frame; images: smoothed background, thresholded,
                   // dilated; components
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride = width
};

struct Point2 {
  std::int32_t x_mm = 0, z_mm = 0;
};

struct Comp {
  std::uint16_t x = 0, y = 0, w = 0, h = 0;
  std::uint32_t pixels = 0, area_x2 = 0;
  bool operator==(const Comp& o) const {
    return x == o.x && y == o.y && w == o.w && h == o.h && pixels == o.pixels &&
           area_x2 == o.area_x2;
  }
};

struct Case {
  Kind kind = Kind::kGaussian;
  std::string name;
  std::vector<std::int32_t> params;
  std::vector<Point2> points;
  std::vector<Image> images;
  std::vector<Comp> comps;
};

// ---- writing -------------------------------------------------------------------------------
namespace detail {
inline void put(std::vector<std::uint8_t>& o, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) o.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline bool is_binary(const Image& im) {
  for (auto p : im.pixels)
    if (p != 0 && p != 255) return false;
  return true;
}
}  // namespace detail

inline std::vector<std::uint8_t> encode(const std::vector<Case>& cases) {
  using detail::put;
  std::vector<std::uint8_t> o(kMagic, kMagic + 8);
  put(o, static_cast<std::uint32_t>(cases.size()), 4);
  for (const Case& c : cases) {
    put(o, static_cast<std::uint8_t>(c.kind), 1);
    put(o, static_cast<std::uint32_t>(c.name.size()), 1);
    o.insert(o.end(), c.name.begin(), c.name.end());
    put(o, static_cast<std::uint32_t>(c.params.size()), 1);
    for (auto p : c.params) put(o, static_cast<std::uint32_t>(p), 4);
    put(o, static_cast<std::uint32_t>(c.points.size()), 4);
    for (auto p : c.points) {
      put(o, static_cast<std::uint32_t>(p.x_mm), 4);
      put(o, static_cast<std::uint32_t>(p.z_mm), 4);
    }
    put(o, static_cast<std::uint32_t>(c.images.size()), 1);
    for (const Image& im : c.images) {
      put(o, static_cast<std::uint32_t>(im.width), 2);
      put(o, static_cast<std::uint32_t>(im.height), 2);
      const bool bin = detail::is_binary(im);
      put(o, bin ? 1u : 0u, 1);
      if (!bin) {
        o.insert(o.end(), im.pixels.begin(), im.pixels.end());
      } else {
        std::vector<std::uint8_t> bits((im.pixels.size() + 7) / 8, 0);
        for (std::size_t i = 0; i < im.pixels.size(); ++i)
          if (im.pixels[i]) bits[i / 8] = static_cast<std::uint8_t>(bits[i / 8] | (1u << (i % 8)));
        o.insert(o.end(), bits.begin(), bits.end());
      }
    }
    put(o, static_cast<std::uint32_t>(c.comps.size()), 4);
    for (const Comp& k : c.comps) {
      put(o, k.x, 2);
      put(o, k.y, 2);
      put(o, k.w, 2);
      put(o, k.h, 2);
      put(o, k.pixels, 4);
      put(o, k.area_x2, 4);
    }
  }
  return o;
}

// ---- reading -------------------------------------------------------------------------------
class Reader {
 public:
  explicit Reader(const std::vector<std::uint8_t>& b) : b_(b) {}
  bool ok() const { return ok_; }
  std::uint32_t get(int bytes) {
    std::uint32_t v = 0;
    if (pos_ + static_cast<std::size_t>(bytes) > b_.size()) {
      ok_ = false;
      return 0;
    }
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint32_t>(b_[pos_++]) << (8 * i);
    return v;
  }
  bool take(std::size_t n, std::vector<std::uint8_t>* out) {
    if (pos_ + n > b_.size()) return ok_ = false;
    out->assign(b_.begin() + static_cast<std::ptrdiff_t>(pos_),
                b_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    pos_ += n;
    return true;
  }
  bool at_end() const { return pos_ == b_.size(); }

 private:
  const std::vector<std::uint8_t>& b_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// Parses a golden file; on failure returns false with a reason in *error.
inline bool decode(const std::vector<std::uint8_t>& bytes, std::vector<Case>* cases,
                   std::string* error) {
  cases->clear();
  if (bytes.size() < 12 || !std::equal(kMagic, kMagic + 8, bytes.begin())) {
    *error = "not a golden file (bad magic)";
    return false;
  }
  Reader r(bytes);
  std::vector<std::uint8_t> skip;
  r.take(8, &skip);
  const std::uint32_t n = r.get(4);
  for (std::uint32_t i = 0; i < n && r.ok(); ++i) {
    Case c;
    c.kind = static_cast<Kind>(r.get(1));
    std::vector<std::uint8_t> name;
    r.take(r.get(1), &name);
    c.name.assign(name.begin(), name.end());
    const std::uint32_t np = r.get(1);
    for (std::uint32_t k = 0; k < np; ++k) c.params.push_back(static_cast<std::int32_t>(r.get(4)));
    const std::uint32_t npts = r.get(4);
    if (npts > bytes.size()) break;
    for (std::uint32_t k = 0; k < npts; ++k) {
      Point2 p;
      p.x_mm = static_cast<std::int32_t>(r.get(4));
      p.z_mm = static_cast<std::int32_t>(r.get(4));
      c.points.push_back(p);
    }
    const std::uint32_t nim = r.get(1);
    for (std::uint32_t k = 0; k < nim && r.ok(); ++k) {
      Image im;
      im.width = static_cast<int>(r.get(2));
      im.height = static_cast<int>(r.get(2));
      const std::uint32_t enc = r.get(1);
      const std::size_t count = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
      if (enc == 0) {
        r.take(count, &im.pixels);
      } else {
        std::vector<std::uint8_t> bits;
        r.take((count + 7) / 8, &bits);
        im.pixels.assign(count, 0);
        for (std::size_t p = 0; p < count && p / 8 < bits.size(); ++p)
          im.pixels[p] = (bits[p / 8] >> (p % 8)) & 1u ? 255 : 0;
      }
      c.images.push_back(std::move(im));
    }
    const std::uint32_t nc = r.get(4);
    if (nc > bytes.size()) break;
    for (std::uint32_t k = 0; k < nc; ++k) {
      Comp m;
      m.x = static_cast<std::uint16_t>(r.get(2));
      m.y = static_cast<std::uint16_t>(r.get(2));
      m.w = static_cast<std::uint16_t>(r.get(2));
      m.h = static_cast<std::uint16_t>(r.get(2));
      m.pixels = r.get(4);
      m.area_x2 = r.get(4);
      c.comps.push_back(m);
    }
    cases->push_back(std::move(c));
  }
  if (!r.ok() || cases->size() != n || !r.at_end()) {
    *error = "truncated or malformed golden file";
    return false;
  }
  return true;
}

inline bool read_file(const std::string& path, std::vector<std::uint8_t>* out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  out->clear();
  std::uint8_t buf[65536];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out->insert(out->end(), buf, buf + n);
  std::fclose(f);
  return true;
}

inline bool load(const std::string& path, std::vector<Case>* cases, std::string* error) {
  std::vector<std::uint8_t> bytes;
  if (!read_file(path, &bytes)) {
    *error = "cannot read " + path;
    return false;
  }
  if (!decode(bytes, cases, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace lxg::golden
