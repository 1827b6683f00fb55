// Bounds-checked little-endian writing and reading of wire formats (the alert message, the
// config blob). Fields are stored byte by byte, never by casting packed structs, so layout and
// endianness are the code's, not the compiler's.
//
// Neither class fails loudly mid-way: a write past the end or a read past the end is refused,
// latches ok() == false, and writes nothing / reads zeros, so an encoder or decoder checks
// ok() once at the end instead of after every field.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/fixed.h"
#include "lxguard/base/span.h"

namespace lxg {

class ByteWriter {
 public:
  explicit ByteWriter(MutableByteSpan out) : out_(out) {}

  void u8(std::uint8_t v) {
    if (std::uint8_t* p = take(1)) p[0] = v;
  }
  void u16(std::uint16_t v) {
    if (std::uint8_t* p = take(2)) store_le16(p, v);
  }
  void u32(std::uint32_t v) {
    if (std::uint8_t* p = take(4)) store_le32(p, v);
  }
  void u64(std::uint64_t v) {
    if (std::uint8_t* p = take(8)) {
      store_le32(p, static_cast<std::uint32_t>(v));
      store_le32(p + 4, static_cast<std::uint32_t>(v >> 32));
    }
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void bytes(const std::uint8_t* src, std::size_t n) {
    if (std::uint8_t* p = take(n))
      for (std::size_t i = 0; i < n; ++i) p[i] = src[i];
  }

  bool ok() const { return ok_; }
  std::size_t size() const { return pos_; }  // bytes written so far

 private:
  std::uint8_t* take(std::size_t n) {
    if (!ok_ || n > out_.size() - pos_) {
      ok_ = false;
      return nullptr;
    }
    std::uint8_t* p = out_.data() + pos_;
    pos_ += n;
    return p;
  }
  MutableByteSpan out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

class ByteReader {
 public:
  explicit ByteReader(ByteSpan in) : in_(in) {}

  std::uint8_t u8() {
    const std::uint8_t* p = take(1);
    return p ? p[0] : 0;
  }
  std::uint16_t u16() {
    const std::uint8_t* p = take(2);
    return p ? load_le16(p) : 0;
  }
  std::uint32_t u32() {
    const std::uint8_t* p = take(4);
    return p ? load_le32(p) : 0;
  }
  std::uint64_t u64() {
    const std::uint8_t* p = take(8);
    return p ? (std::uint64_t{load_le32(p + 4)} << 32) | load_le32(p) : 0;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }

  bool ok() const { return ok_; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }

 private:
  const std::uint8_t* take(std::size_t n) {
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return nullptr;
    }
    const std::uint8_t* p = in_.data() + pos_;
    pos_ += n;
    return p;
  }
  ByteSpan in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// Adapters for a layout written once as a template over field operations (config blob,
// calibration file): `io.u16(x)` writes a value with FieldWriter and fills a reference with
// FieldReader; reserved fields are written as zeros, and read back noting any that is not.
struct FieldWriter {
  ByteWriter w;
  void u8(std::uint8_t v) { w.u8(v); }
  void u16(std::uint16_t v) { w.u16(v); }
  void u32(std::uint32_t v) { w.u32(v); }
  void i32(std::int32_t v) { w.i32(v); }
  void i16(std::int16_t v) { w.u16(static_cast<std::uint16_t>(v)); }
  void reserved8() { w.u8(0); }
  void reserved16() { w.u16(0); }
};

struct FieldReader {
  ByteReader r;
  bool reserved_clear = true;
  void u8(std::uint8_t& v) { v = r.u8(); }
  void u16(std::uint16_t& v) { v = r.u16(); }
  void u32(std::uint32_t& v) { v = r.u32(); }
  void i32(std::int32_t& v) { v = r.i32(); }
  void i16(std::int16_t& v) { v = static_cast<std::int16_t>(r.u16()); }
  // Read first, then fold in: a short-circuit would skip the read and shift every later field.
  void reserved8() {
    const bool zero = r.u8() == 0;
    reserved_clear = reserved_clear && zero;
  }
  void reserved16() {
    const bool zero = r.u16() == 0;
    reserved_clear = reserved_clear && zero;
  }
};

}  // namespace lxg
