#include "tools/lib/render.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

namespace lxg::tools {
namespace {

// 3 x 5 digits, one row per byte, bit 2 = left column.
constexpr std::uint8_t kDigits[10][5] = {
    {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};

std::string digits_of(std::uint32_t v) { return std::to_string(v); }

void fill(RgbImage* img, int x0, int y0, int x1, int y1, const Rgb& c) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) img->set(x, y, c);
}

}  // namespace

void RgbImage::set(int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::uint8_t* p = at(x, y);
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

std::vector<std::uint8_t> upscale(ConstImageView src, int scale) {
  const int w = src.width * scale, h = src.height * scale;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] =
          src.at(static_cast<std::size_t>(x / scale), static_cast<std::size_t>(y / scale));
  return out;
}

RgbImage upscale_grey(ConstImageView src, int scale) {
  RgbImage img(src.width * scale, src.height * scale);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t v = src.at(static_cast<std::size_t>(x / scale), static_cast<std::size_t>(y / scale));
      img.set(x, y, {v, v, v});
    }
  return img;
}

void draw_box(RgbImage* img, int x, int y, int w, int h, int scale, int thickness, const Rgb& c) {
  const int x0 = x * scale, y0 = y * scale, x1 = (x + w) * scale, y1 = (y + h) * scale;  // exclusive ends
  fill(img, x0, y0, x1, y0 + thickness, c);
  fill(img, x0, y1 - thickness, x1, y1, c);
  fill(img, x0, y0, x0 + thickness, y1, c);
  fill(img, x1 - thickness, y0, x1, y1, c);
}

int number_width(std::uint32_t value, int font_scale) {
  const int n = static_cast<int>(digits_of(value).size());
  return (4 * n - 1) * font_scale;
}

int draw_number(RgbImage* img, int x, int y, std::uint32_t value, int s, const Rgb& c) {
  int cx = x;
  for (char ch : digits_of(value)) {
    const std::uint8_t* glyph = kDigits[ch - '0'];
    for (int row = 0; row < 5; ++row)
      for (int col = 0; col < 3; ++col)
        if ((glyph[row] >> (2 - col)) & 1u) fill(img, cx + col * s, y + row * s, cx + (col + 1) * s, y + (row + 1) * s, c);
    cx += 4 * s;
  }
  return number_width(value, s);
}

bool write_png_grey(const std::string& path, int width, int height, const std::vector<std::uint8_t>& pixels,
                    std::string* error) {
  if (stbi_write_png(path.c_str(), width, height, 1, pixels.data(), width) == 0) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

bool write_png_rgb(const std::string& path, const RgbImage& img, std::string* error) {
  if (stbi_write_png(path.c_str(), img.width, img.height, 3, img.pixels.data(), img.width * 3) == 0) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

std::vector<std::uint8_t> png_bytes(int width, int height, int channels, const std::uint8_t* pixels) {
  std::vector<std::uint8_t> out;
  auto append = [](void* context, void* data, int size) {
    auto* v = static_cast<std::vector<std::uint8_t>*>(context);
    const auto* b = static_cast<const std::uint8_t*>(data);
    v->insert(v->end(), b, b + size);
  };
  if (stbi_write_png_to_func(append, &out, width, height, channels, pixels, width * channels) == 0) out.clear();
  return out;
}

}  // namespace lxg::tools
