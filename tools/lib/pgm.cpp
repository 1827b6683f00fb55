#include "tools/lib/pgm.h"

#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>

namespace lxg::tools {
namespace {

// Skips whitespace and '#' comments (to the end of the line) in a PNM header.
void skip_space(const std::vector<std::uint8_t>& b, std::size_t* pos) {
  while (*pos < b.size()) {
    if (b[*pos] == '#') {
      while (*pos < b.size() && b[*pos] != '\n' && b[*pos] != '\r') ++*pos;
    } else if (std::isspace(b[*pos])) {
      ++*pos;
    } else {
      return;
    }
  }
}

bool read_number(const std::vector<std::uint8_t>& b, std::size_t* pos, long* value) {
  skip_space(b, pos);
  if (*pos >= b.size() || !std::isdigit(b[*pos])) return false;
  long v = 0;
  while (*pos < b.size() && std::isdigit(b[*pos])) {
    v = v * 10 + (b[*pos] - '0');
    if (v > 1000000) return false;
    ++*pos;
  }
  *value = v;
  return true;
}

}  // namespace

bool parse_pgm(const std::vector<std::uint8_t>& b, const std::string& name, PgmImage* out,
               std::string* error) {
  if (b.size() < 2 || b[0] != 'P' || (b[1] < '1' || b[1] > '7')) {
    *error = name + ": not a PGM file (no P5 magic)";
    return false;
  }
  if (b[1] == '2') {
    *error = name + ": ASCII PGM (P2) is not supported, only binary P5";
    return false;
  }
  if (b[1] != '5') {
    *error = name + ": a P" + std::string(1, static_cast<char>(b[1])) + " file, not a greyscale PGM (P5)";
    return false;
  }
  std::size_t pos = 2;
  long w = 0, h = 0, maxval = 0;
  if (!read_number(b, &pos, &w) || !read_number(b, &pos, &h) || !read_number(b, &pos, &maxval)) {
    *error = name + ": bad PGM header (width, height and maxval expected)";
    return false;
  }
  if (w < 1 || h < 1) {
    *error = name + ": image size " + std::to_string(w) + "x" + std::to_string(h) + " is empty";
    return false;
  }
  if (maxval != 255) {
    *error = name + ": maxval " + std::to_string(maxval) + " is not supported, only 8-bit (maxval 255)";
    return false;
  }
  if (pos >= b.size() || !std::isspace(b[pos])) {
    *error = name + ": bad PGM header (no whitespace after maxval)";
    return false;
  }
  ++pos;  // exactly one whitespace byte before the pixels
  const std::size_t need = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (b.size() - pos < need) {
    *error = name + ": truncated pixel data (" + std::to_string(b.size() - pos) + " of " +
             std::to_string(need) + " bytes)";
    return false;
  }
  out->width = static_cast<int>(w);
  out->height = static_cast<int>(h);
  out->pixels.assign(b.begin() + static_cast<std::ptrdiff_t>(pos),
                     b.begin() + static_cast<std::ptrdiff_t>(pos + need));
  return true;
}

bool read_pgm(const std::string& path, PgmImage* out, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = path + ": cannot open";
    return false;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_pgm(bytes, path, out, error);
}

std::vector<std::uint8_t> encode_pgm(const PgmImage& img) {
  const std::string header = "P5\n" + std::to_string(img.width) + " " + std::to_string(img.height) + "\n255\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  out.insert(out.end(), img.pixels.begin(), img.pixels.end());
  return out;
}

bool write_pgm(const std::string& path, const PgmImage& img, std::string* error) {
  const auto bytes = encode_pgm(img);
  std::ofstream f(path, std::ios::binary);
  if (!f || !f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

}  // namespace lxg::tools
