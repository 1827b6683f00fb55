// Test support (not a test file): writing and reading capture files for the capture tests
// (classic pcap in both byte orders and precisions, pcapng), without libpcap. Header-only.
#pragma once

#include <unistd.h>

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "lxguard/ingest/capture.h"
#include "tests/support/lidar_test_data.h"

namespace lxgtest {

using Bytes = std::vector<std::uint8_t>;

inline std::string temp_path(const std::string& name) { return "/tmp/lxg-test-" + std::to_string(getpid()) + "-" + name; }

inline void write_file(const std::string& path, const Bytes& b) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  if (!b.empty()) REQUIRE(std::fwrite(b.data(), 1, b.size(), f) == b.size());
  std::fclose(f);
}

struct Rec {
  Bytes data;
  std::uint64_t ts_ns;
  std::uint32_t orig;
};

inline std::vector<Rec> read_mine(const std::string& path, std::string* end_error = nullptr) {
  Bytes file = lxgtest::read_file(path);
  lxg::CaptureReader r;
  std::vector<Rec> out;
  if (!r.open(lxg::ByteSpan(file.data(), file.size()))) return out;
  lxg::CaptureRecord rec;
  lxg::Status s;
  while ((s = r.next(&rec))) out.push_back({Bytes(rec.data.begin(), rec.data.end()), rec.timestamp_ns, rec.original_length});
  if (end_error) *end_error = s.code() == lxg::StatusCode::kNotFound ? "" : s.reason();
  return out;
}

inline void same(const std::vector<Rec>& a, const std::vector<Rec>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("record " << i);
    CHECK(a[i].data == b[i].data);
    CHECK(a[i].ts_ns == b[i].ts_ns);
    CHECK(a[i].orig == b[i].orig);
  }
}

inline void put32(Bytes& b, std::uint32_t v, bool be) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(be ? v >> (24 - 8 * i) : v >> (8 * i)));
}
inline void put16(Bytes& b, std::uint16_t v, bool be) {
  b.push_back(static_cast<std::uint8_t>(be ? v >> 8 : v));
  b.push_back(static_cast<std::uint8_t>(be ? v : v >> 8));
}

// Rewrites a little-endian microsecond pcap as big-endian (optionally nanosecond).
inline Bytes to_big_endian(const Bytes& le, bool nano) {
  Bytes be;
  put32(be, nano ? 0xA1B23C4D : 0xA1B2C3D4, true);
  put16(be, 2, true);
  put16(be, 4, true);
  put32(be, 0, true);
  put32(be, 0, true);
  put32(be, 65535, true);
  put32(be, 1, true);
  std::size_t o = 24;
  while (o + 16 <= le.size()) {
    auto u = [&](std::size_t at) { return std::uint32_t(le[at]) | le[at + 1] << 8 | le[at + 2] << 16 | std::uint32_t(le[at + 3]) << 24; };
    const std::uint32_t incl = u(o + 8);
    put32(be, u(o), true);
    put32(be, nano ? u(o + 4) * 1000 + 7 : u(o + 4), true);
    put32(be, incl, true);
    put32(be, u(o + 12), true);
    be.insert(be.end(), le.begin() + static_cast<std::ptrdiff_t>(o + 16), le.begin() + static_cast<std::ptrdiff_t>(o + 16 + incl));
    o += 16 + incl;
  }
  return be;
}

// pcapng: SHB, IDBs (link type, tsresol), packets on interfaces.
struct NgPacket {
  std::uint32_t iface;
  std::uint64_t ticks;
  Bytes data;
  bool simple = false;
};
inline Bytes make_pcapng(bool be, const std::vector<std::pair<std::uint16_t, int>>& ifaces, const std::vector<NgPacket>& pkts,
                  bool extra_blocks = true) {
  Bytes f;
  auto block = [&](std::uint32_t type, const Bytes& body) {
    const std::uint32_t total = static_cast<std::uint32_t>(12 + ((body.size() + 3) & ~std::size_t{3}));
    put32(f, type, be);
    put32(f, total, be);
    f.insert(f.end(), body.begin(), body.end());
    f.insert(f.end(), (4 - body.size() % 4) % 4, 0);
    put32(f, total, be);
  };
  Bytes shb;
  put32(shb, 0x1A2B3C4D, be);
  put16(shb, 1, be);
  put16(shb, 0, be);
  put32(shb, 0xFFFFFFFF, be);
  put32(shb, 0xFFFFFFFF, be);
  block(0x0A0D0D0A, shb);
  for (auto [lt, res] : ifaces) {
    Bytes idb;
    put16(idb, lt, be);
    put16(idb, 0, be);
    put32(idb, 0, be);
    if (res >= 0) {
      put16(idb, 9, be);
      put16(idb, 1, be);
      idb.insert(idb.end(), {static_cast<std::uint8_t>(res), 0, 0, 0});
    }
    put16(idb, 0, be);
    put16(idb, 0, be);
    block(1, idb);
  }
  if (extra_blocks) block(5, Bytes(20, 0));  // an interface statistics block: skipped
  for (const auto& p : pkts) {
    Bytes b;
    if (p.simple) {
      put32(b, static_cast<std::uint32_t>(p.data.size()), be);
      b.insert(b.end(), p.data.begin(), p.data.end());
      block(3, b);
      continue;
    }
    put32(b, p.iface, be);
    put32(b, static_cast<std::uint32_t>(p.ticks >> 32), be);
    put32(b, static_cast<std::uint32_t>(p.ticks), be);
    put32(b, static_cast<std::uint32_t>(p.data.size()), be);
    put32(b, static_cast<std::uint32_t>(p.data.size() + 10), be);  // "snapped" by 10 bytes
    b.insert(b.end(), p.data.begin(), p.data.end());
    block(6, b);
  }
  return f;
}

}  // namespace lxgtest
