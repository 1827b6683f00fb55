// Status and Result: error returns that carry their reason.
//
// Device code has no exceptions, so every fallible call returns a [[nodiscard]] Status or
// Result<T>. A Status is a code plus a static reason string ("ipv4: bad header checksum"),
// never a bare bool: the caller can count it, log it, and show it to an engineer.
// Reasons must be string literals (or otherwise static): a Status never owns memory.
#pragma once

#include <cstdint>
#include <utility>

namespace lxg {

enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,   // a setting or argument is impossible
  kOutOfRange,        // an index or value outside its valid range
  kMalformed,         // input bytes that do not parse (a bad packet, a bad file)
  kUnsupported,       // well-formed input we refuse on purpose (an HDL-32E packet)
  kResourceExhausted, // a fixed-capacity buffer is full
  kNotFound,
  kUnavailable,       // hardware or data not there (link down, no sweep yet)
  kDataLoss,          // integrity check failed (CRC, MAC)
  kFailedPrecondition,
  kInternal,
};

const char* status_code_name(StatusCode code);

class [[nodiscard]] Status {
 public:
  constexpr Status() = default;  // ok
  constexpr Status(StatusCode code, const char* reason) : code_(code), reason_(reason) {}

  static constexpr Status ok() { return Status(); }

  constexpr bool is_ok() const { return code_ == StatusCode::kOk; }
  constexpr explicit operator bool() const { return is_ok(); }
  constexpr StatusCode code() const { return code_; }
  // Never null: "ok" for a good status.
  constexpr const char* reason() const { return reason_ ? reason_ : "ok"; }

  // Explicitly discard a status where ignoring it is the documented intent.
  constexpr void ignore() const {}

 private:
  StatusCode code_ = StatusCode::kOk;
  const char* reason_ = nullptr;
};

// A value or the Status explaining its absence. T must be default-constructible
// (device types are plain aggregates); no heap, no exceptions.
template <typename T>
class [[nodiscard]] Result {
 public:
  constexpr Result(const T& value) : value_(value) {}            // NOLINT: implicit by design
  constexpr Result(T&& value) : value_(std::move(value)) {}      // NOLINT
  constexpr Result(Status status) : status_(status) {            // NOLINT
    if (status_.is_ok()) status_ = Status(StatusCode::kInternal, "Result built from ok Status");
  }

  constexpr bool is_ok() const { return status_.is_ok(); }
  constexpr explicit operator bool() const { return is_ok(); }
  constexpr Status status() const { return status_; }
  constexpr const T& value() const { return value_; }
  constexpr T& value() { return value_; }
  constexpr const T& operator*() const { return value_; }
  constexpr T& operator*() { return value_; }
  constexpr const T* operator->() const { return &value_; }
  constexpr T* operator->() { return &value_; }
  constexpr T value_or(const T& fallback) const { return is_ok() ? value_ : fallback; }

 private:
  T value_{};
  Status status_{};
};

}  // namespace lxg

// Propagate a failed Status from an expression returning Status.
#define LXG_TRY(expr)                             \
  do {                                            \
    ::lxg::Status lxg_try_status_ = (expr);       \
    if (!lxg_try_status_.is_ok()) return lxg_try_status_; \
  } while (0)

// Assign the value of a Result to `lhs`, or return its Status.
#define LXG_CONCAT_INNER_(a, b) a##b
#define LXG_CONCAT_(a, b) LXG_CONCAT_INNER_(a, b)
#define LXG_ASSIGN_OR_RETURN(lhs, expr) \
  LXG_ASSIGN_OR_RETURN_IMPL_(LXG_CONCAT_(lxg_result_, __LINE__), lhs, expr)
#define LXG_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.is_ok()) return tmp.status();           \
  lhs = std::move(tmp.value())
