// StaticVector<T, N>: a vector with fixed capacity N in its own storage, no heap.
//
// Full policy is explicit and never silent: push_back on a full vector returns
// kResourceExhausted and leaves the contents unchanged; the vector also counts how many
// pushes it refused (`dropped()`), so a caller that chooses to carry on can still report
// the overflow ("ccl: 3 components over capacity") instead of losing it.
// T must be default-constructible and copyable (device types are plain aggregates).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg {

template <typename T, std::size_t N>
class StaticVector {
  static_assert(N > 0, "StaticVector needs a capacity");

 public:
  static constexpr std::size_t kCapacity = N;

  constexpr std::size_t size() const { return size_; }
  static constexpr std::size_t capacity() { return N; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr bool full() const { return size_ == N; }
  // Pushes refused since the last clear().
  constexpr std::uint32_t dropped() const { return dropped_; }

  Status push_back(const T& value) {
    if (size_ == N) {
      ++dropped_;
      return Status(StatusCode::kResourceExhausted, "static_vector: full");
    }
    items_[size_++] = value;
    return Status::ok();
  }
  // Counts n items refused without offering them (a caller that knows they cannot be held).
  constexpr void add_dropped(std::uint32_t n) { dropped_ += n; }
  // Removes the last element; no-op when empty.
  constexpr void pop_back() {
    if (size_ > 0) --size_;
  }
  // Removes element i by moving the later ones down (keeps order).
  void erase(std::size_t i) {
    if (i >= size_ || size_ > N) return;  // size_ > N never holds; it tells GCC the bound
    for (std::size_t k = i; k + 1 < size_; ++k) items_[k] = items_[k + 1];
    --size_;
  }
  constexpr void clear() {
    size_ = 0;
    dropped_ = 0;
  }

  constexpr T& operator[](std::size_t i) { return items_[i]; }
  constexpr const T& operator[](std::size_t i) const { return items_[i]; }
  constexpr T& back() { return items_[size_ - 1]; }
  constexpr const T& back() const { return items_[size_ - 1]; }
  constexpr T* data() { return items_; }
  constexpr const T* data() const { return items_; }
  constexpr T* begin() { return items_; }
  constexpr T* end() { return items_ + size_; }
  constexpr const T* begin() const { return items_; }
  constexpr const T* end() const { return items_ + size_; }

  constexpr Span<T> span() { return Span<T>(items_, size_); }
  constexpr Span<const T> span() const { return Span<const T>(items_, size_); }

 private:
  T items_[N]{};
  std::size_t size_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace lxg
