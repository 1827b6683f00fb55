// capture: the pcap / pcapng / raw payload parser on every real capture, on files built here
// (both byte orders and timestamp precisions, pcapng sections, interfaces of other link types,
// other blocks), and truncated at every byte: never read past, always reported. Portable (no
// libpcap): it runs on 32-bit ARM too. tests/host/test_pcap.cpp compares with libpcap.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "lxguard/ingest/capture.h"
#include "tests/support/capture_files.h"

using namespace lxg;
using namespace lxgtest;

TEST_CASE("capture: record counts of every real capture (data README)") {
  struct Case {
    std::string path;
    std::size_t records;
  };
  const Case cases[] = {{kVeloview, 1902 + 367}, {kMrpt, 293 + 57}, {kRustExample, 84}, {kRustVlp16, 84 + 16},
                        {kNebula, 603},          {kGoPcap, 1000},    {kHdl32eMrpt, 500}, {kHdl32eRust, 100},
                        {kVlp32c, 379}};
  for (const auto& c : cases) {
    INFO(c.path);
    std::string end;
    const auto recs = read_mine(c.path, &end);
    CHECK(recs.size() == c.records);
    CHECK(end.empty());
    Bytes file = read_file(c.path);
    CaptureReader r;
    REQUIRE(r.open(ByteSpan(file.data(), file.size())));
    CHECK(r.format() == CaptureFormat::kPcap);
    CHECK(r.link_type() == 1);
  }
}

TEST_CASE("capture: raw payload files") {
  Bytes raw = read_file(kGoRecording);
  REQUIRE(raw.size() == 1206000);
  CaptureReader r;
  REQUIRE(r.open_raw(ByteSpan(raw.data(), raw.size()), 1206));
  CaptureRecord rec;
  std::size_t n = 0;
  while (r.next(&rec)) {
    CHECK(rec.data.size() == 1206);
    CHECK(rec.data.data() == raw.data() + 1206 * n);
    ++n;
  }
  CHECK(n == 1000);
  raw.resize(1206 * 2 + 100);
  REQUIRE(r.open_raw(ByteSpan(raw.data(), raw.size()), 1206));
  n = 0;
  Status s;
  while ((s = r.next(&rec))) ++n;
  CHECK(n == 2);
  CHECK(s.code() == StatusCode::kDataLoss);
  CHECK(r.dropped()[CaptureDrop::kTruncatedRecord] == 1);
  CHECK_FALSE(r.open_raw(ByteSpan(raw.data(), raw.size()), 0));
}

TEST_CASE("capture: not a capture") {
  CaptureReader r;
  const Bytes text = read_file(kData + "README.md");
  Status s = r.open(ByteSpan(text.data(), text.size()));
  CHECK(s.code() == StatusCode::kMalformed);
  CHECK(std::string(s.reason()).find("unknown magic number") != std::string::npos);
  CHECK_FALSE(r.open(ByteSpan()));
  Bytes ethless = make_pcap({});
  ethless[20] = 101;  // raw IP link type
  s = r.open(ByteSpan(ethless.data(), ethless.size()));
  CHECK(s.code() == StatusCode::kUnsupported);
  CaptureRecord rec;
  CaptureReader closed;
  CHECK_FALSE(closed.next(&rec));
}

TEST_CASE("capture: big-endian and nanosecond classic pcap") {
  const Bytes le = lxgtest::read_file(lxgtest::kMrpt);
  const auto ref = read_mine(lxgtest::kMrpt);
  for (bool nano : {false, true}) {
    const std::string path = temp_path(nano ? "be-ns.pcap" : "be-us.pcap");
    write_file(path, to_big_endian(le, nano));
    const auto got = read_mine(path);
    REQUIRE(got.size() == ref.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].data == ref[i].data);
      CHECK(got[i].ts_ns == (nano ? ref[i].ts_ns + 7 : ref[i].ts_ns));
    }
    std::remove(path.c_str());
  }
}

TEST_CASE("capture: pcapng sections in both byte orders, tsresol, SPB, other link types and blocks") {
  const auto frames = read_mine(lxgtest::kRustExample);
  for (bool be : {false, true}) {
    INFO((be ? "big" : "little") << "-endian");
    // Interface 0: Ethernet in ns; 1: Ethernet default (us); 2: raw IP (101), skipped.
    std::vector<NgPacket> pk;
    for (std::size_t i = 0; i < 12; ++i) pk.push_back({static_cast<std::uint32_t>(i % 3), 1000000000ull * i + 5, frames[i].data});
    pk.push_back({0, 0, frames[12].data, true});
    pk.push_back({7, 0, frames[13].data});  // no such interface
    const std::string path = temp_path(be ? "be.pcapng" : "le.pcapng");
    write_file(path, make_pcapng(be, {{1, 9}, {1, -1}, {101, 6}}, pk));
    Bytes file = lxgtest::read_file(path);
    CaptureReader r;
    REQUIRE(r.open(ByteSpan(file.data(), file.size())));
    CHECK(r.format() == CaptureFormat::kPcapNg);
    CaptureRecord rec;
    std::vector<CaptureRecord> got;
    while (r.next(&rec)) got.push_back(rec);
    REQUIRE(got.size() == 9);  // 8 Ethernet EPBs + the SPB
    std::size_t k = 0;
    for (std::size_t i = 0; i < 12; ++i) {
      if (i % 3 == 2) continue;
      CHECK(Bytes(got[k].data.begin(), got[k].data.end()) == frames[i].data);
      CHECK(got[k].snapped);
      CHECK(got[k].original_length == frames[i].data.size() + 10);
      const std::uint64_t ticks = 1000000000ull * i + 5;
      CHECK(got[k].timestamp_ns == (i % 3 == 0 ? ticks : ticks * 1000));
      ++k;
    }
    CHECK(Bytes(got[8].data.begin(), got[8].data.end()) == frames[12].data);
    CHECK(r.dropped()[CaptureDrop::kNotEthernet] == 4);
    CHECK(r.dropped()[CaptureDrop::kUnknownInterface] == 1);
    CHECK(r.dropped()[CaptureDrop::kSkippedBlocks] == 1);
    std::remove(path.c_str());
  }
}
TEST_CASE("capture: pcapng timestamp resolutions") {
  CHECK(pcapng_timestamp_ns(5, 6) == 5000);
  CHECK(pcapng_timestamp_ns(5, 9) == 5);
  CHECK(pcapng_timestamp_ns(5000, 12) == 5);
  CHECK(pcapng_timestamp_ns(3, 0) == 3000000000ull);
  CHECK(pcapng_timestamp_ns(1ull << 30, 0x80 | 30) == 1000000000ull);
  CHECK(pcapng_timestamp_ns((3ull << 40) + (1ull << 39), 0x80 | 40) == 3500000000ull);
}

TEST_CASE("capture: truncated files at every cut end cleanly with the reason, never read past") {
  const auto frames = read_mine(lxgtest::kMrpt);
  const Bytes pcap = lxgtest::make_pcap({frames[0].data, frames[1].data, frames[2].data});
  const Bytes ng = make_pcapng(false, {{1, -1}}, {{0, 1, frames[0].data}, {0, 2, frames[1].data}}, false);
  for (const Bytes* whole : {&pcap, &ng}) {
    for (std::size_t n = 0; n <= whole->size(); ++n) {
      Bytes cut(whole->begin(), whole->begin() + static_cast<std::ptrdiff_t>(n));  // exact size: ASan sees overreads
      CaptureReader r;
      if (!r.open(ByteSpan(cut.data(), cut.size()))) continue;  // header cut: open() says so
      CaptureRecord rec;
      std::size_t got = 0;
      Status s;
      while ((s = r.next(&rec))) {
        ++got;
        CHECK(rec.data.data() + rec.data.size() <= cut.data() + cut.size());
      }
      const bool at_boundary = s.code() == StatusCode::kNotFound;
      if (!at_boundary) {
        CHECK(s.code() == StatusCode::kDataLoss);
        CHECK(r.dropped()[CaptureDrop::kTruncatedRecord] == 1);
      }
      CHECK(got <= 3);
      CHECK_FALSE(r.next(&rec));  // stays at the end
    }
  }
}

