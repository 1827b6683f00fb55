// CounterSet: one named 32-bit counter per reason, indexed by an enum class.
//
// Every module that drops input (net, vlp16, sweep) keeps its rejection reasons as an enum
// with a matching table of names, so that logs, `lxguard decode --summary` and the pipeline
// can list every counter without knowing the module's reasons. Counters saturate instead of
// wrapping: a counter that reads 4294967295 means "at least that many", never "few".
#pragma once

#include <cstddef>
#include <cstdint>

namespace lxg {

template <typename Reason, std::size_t N>
class CounterSet {
 public:
  static constexpr std::size_t kSize = N;

  // `names` must point to N static strings, in the enum's order.
  explicit constexpr CounterSet(const char* const* names) : names_(names) {}

  constexpr void add(Reason r, std::uint32_t n = 1) {
    std::uint32_t& v = values_[index(r)];
    v = (v > UINT32_MAX - n) ? UINT32_MAX : v + n;
  }
  constexpr std::uint32_t operator[](Reason r) const { return values_[index(r)]; }
  constexpr std::uint32_t value(std::size_t i) const { return i < N ? values_[i] : 0; }
  constexpr const char* name(std::size_t i) const { return i < N ? names_[i] : "?"; }
  static constexpr std::size_t size() { return N; }

  // Sum over every reason (saturating).
  constexpr std::uint32_t total() const {
    std::uint64_t s = 0;
    for (std::size_t i = 0; i < N; ++i) s += values_[i];
    return s > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(s);
  }
  constexpr void clear() {
    for (std::size_t i = 0; i < N; ++i) values_[i] = 0;
  }
  // Calls f(const char* name, std::uint32_t value) for every counter, in enum order.
  template <typename F>
  constexpr void for_each(F&& f) const {
    for (std::size_t i = 0; i < N; ++i) f(names_[i], values_[i]);
  }

 private:
  static constexpr std::size_t index(Reason r) {
    const auto i = static_cast<std::size_t>(r);
    return i < N ? i : N - 1;  // out-of-range enum values land on the last counter, never OOB
  }
  const char* const* names_;
  std::uint32_t values_[N]{};
};

}  // namespace lxg
