// 8-bit image views over caller-owned (static) buffers. One calling convention for every kernel:
// (src view, dst view), row `y` starts at data + y * stride. Views never own memory.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lxg {

struct ImageView {
  std::uint8_t* data = nullptr;
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::size_t stride = 0;  // bytes between rows, >= width

  std::uint8_t* row(std::size_t y) const { return data + y * stride; }
  std::uint8_t& at(std::size_t x, std::size_t y) const { return data[y * stride + x]; }
};

struct ConstImageView {
  const std::uint8_t* data = nullptr;
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::size_t stride = 0;

  ConstImageView() = default;
  ConstImageView(const std::uint8_t* d, std::uint16_t w, std::uint16_t h, std::size_t s)
      : data(d), width(w), height(h), stride(s) {}
  ConstImageView(const ImageView& v)  // NOLINT: a mutable view converts implicitly
      : data(v.data), width(v.width), height(v.height), stride(v.stride) {}
  const std::uint8_t* row(std::size_t y) const { return data + y * stride; }
  std::uint8_t at(std::size_t x, std::size_t y) const { return data[y * stride + x]; }
};

}  // namespace lxg
