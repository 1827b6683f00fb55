// Pictures for `lxguard render` (the paper's Figs. 4 and 5): 8-bit stage images and an RGB
// overview, upscaled by nearest neighbour, with boxes and a built-in digit font, written as PNG
// (stb_image_write).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/image/image.h"

namespace lxg::tools {

using Rgb = std::array<std::uint8_t, 3>;

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major RGB, stride 3 * width

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0) {}
  std::uint8_t* at(int x, int y) { return pixels.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3; }
  void set(int x, int y, const Rgb& c);  // ignores pixels outside the image
};

// Every pixel of `src` as a scale x scale block (scale >= 1); grey in all three channels.
RgbImage upscale_grey(ConstImageView src, int scale);
// The same, one channel.
std::vector<std::uint8_t> upscale(ConstImageView src, int scale);

// The outline of source-pixel box [x, x + w) x [y, y + h) on an image upscaled by `scale`,
// `thickness` output pixels wide, drawn inside the box's scaled pixels.
void draw_box(RgbImage* img, int x, int y, int w, int h, int scale, int thickness, const Rgb& colour);

// Decimal digits in a 3 x 5 font, each font pixel font_scale x font_scale, one font pixel
// between digits; (x, y) is the top-left corner in output pixels. Returns the width drawn.
int draw_number(RgbImage* img, int x, int y, std::uint32_t value, int font_scale, const Rgb& colour);
// Size of draw_number's text.
int number_width(std::uint32_t value, int font_scale);
inline int number_height(int font_scale) { return 5 * font_scale; }

// PNG files; false with "PATH: cannot write" on failure.
bool write_png_grey(const std::string& path, int width, int height, const std::vector<std::uint8_t>& pixels,
                    std::string* error);
bool write_png_rgb(const std::string& path, const RgbImage& img, std::string* error);
// The same in memory (channels 1 or 3, rows packed): the PNG file's bytes (empty on failure).
std::vector<std::uint8_t> png_bytes(int width, int height, int channels, const std::uint8_t* pixels);

}  // namespace lxg::tools
