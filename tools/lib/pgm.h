// Binary 8-bit PGM (P5, maxval 255) files for the host tools: `lxguard image`, tests, render.
// Any other flavour (ASCII P2, 16-bit, other maxval, truncated pixel data) is refused with a
// reason naming the file and what is wrong; nothing is guessed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/image/image.h"

namespace lxg::tools {

struct PgmImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride = width

  PgmImage() = default;
  PgmImage(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0) {}
  ImageView view() {
    return ImageView{pixels.data(), static_cast<std::uint16_t>(width), static_cast<std::uint16_t>(height),
                     static_cast<std::size_t>(width)};
  }
  ConstImageView view() const {
    return ConstImageView(pixels.data(), static_cast<std::uint16_t>(width), static_cast<std::uint16_t>(height),
                          static_cast<std::size_t>(width));
  }
};

// Parses the bytes of a P5 file; `name` is used in the error ("a.pgm: not a binary PGM ...").
bool parse_pgm(const std::vector<std::uint8_t>& bytes, const std::string& name, PgmImage* out,
               std::string* error);
bool read_pgm(const std::string& path, PgmImage* out, std::string* error);
std::vector<std::uint8_t> encode_pgm(const PgmImage& img);
bool write_pgm(const std::string& path, const PgmImage& img, std::string* error);

}  // namespace lxg::tools
