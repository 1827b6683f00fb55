// Span<T>: a non-owning view of contiguous elements (pointer + count).
//
// Kernels borrow views of the pipeline's static buffers; nothing owns through a Span.
// Indexing is unchecked (hot paths); `at()` returns nullptr out of range for code that
// handles untrusted indices. `subspan` clamps instead of reading past the end.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lxg {

template <typename T>
class Span {
 public:
  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : data_(data), size_(size) {}
  template <std::size_t N>
  constexpr Span(T (&array)[N]) : data_(array), size_(N) {}  // NOLINT: implicit by design
  // Span<T> converts to Span<const T>.
  template <typename U>
  constexpr Span(const Span<U>& other) : data_(other.data()), size_(other.size()) {}  // NOLINT

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* at(std::size_t i) const { return i < size_ ? data_ + i : nullptr; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }

  // Elements [offset, offset + count), clamped to the span.
  constexpr Span subspan(std::size_t offset, std::size_t count = SIZE_MAX) const {
    if (offset > size_) offset = size_;
    const std::size_t left = size_ - offset;
    return Span(data_ + offset, count < left ? count : left);
  }
  constexpr Span first(std::size_t count) const { return subspan(0, count); }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

using ByteSpan = Span<const std::uint8_t>;
using MutableByteSpan = Span<std::uint8_t>;

}  // namespace lxg
