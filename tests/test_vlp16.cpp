// vlp16: every field of vlp16-go/packet.bin, returns and their interpolated azimuth and time
// against a double-precision reference, dual-return merging, each rejection, the model
// identification on every real capture, and position packets from the MRPT capture.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "lxguard/ingest/vlp16.h"
#include "tests/support/lidar_test_data.h"

using namespace lxg;

namespace {

std::uint16_t le16(const std::vector<std::uint8_t>& b, std::size_t at) { return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8)); }

std::vector<std::uint8_t> packet_bin() {
  auto p = lxgtest::read_file(lxgtest::kGoPacket);
  REQUIRE(p.size() == 1206);
  return p;
}

Status parse(const std::vector<std::uint8_t>& b, DataPacket* p, Vlp16Counters* c) {
  return parse_data_packet(ByteSpan(b.data(), b.size()), p, c);
}

// A synthetic single-return packet: azimuth az0 + b * step per block, ranges from a pattern.
std::vector<std::uint8_t> synthetic(std::uint16_t az0, std::uint16_t step, std::uint32_t ts, std::uint8_t mode = 0x37,
                                    std::uint8_t product = 0x22) {
  std::vector<std::uint8_t> b(1206, 0);
  const bool dual = mode == 0x39;
  for (std::size_t k = 0; k < 12; ++k) {
    const std::size_t o = k * 100;
    b[o] = 0xFF, b[o + 1] = 0xEE;
    const std::uint32_t az = (az0 + (dual ? k / 2 : k) * step) % 36000;
    b[o + 2] = static_cast<std::uint8_t>(az), b[o + 3] = static_cast<std::uint8_t>(az >> 8);
    for (std::size_t c = 0; c < 32; ++c) {
      const std::uint16_t raw = static_cast<std::uint16_t>(1000 + (c & 15) * 10);  // c and c+16 agree
      b[o + 4 + 3 * c] = static_cast<std::uint8_t>(raw), b[o + 5 + 3 * c] = static_cast<std::uint8_t>(raw >> 8);
      b[o + 6 + 3 * c] = static_cast<std::uint8_t>(c);
    }
  }
  for (int i = 0; i < 4; ++i) b[1200 + i] = static_cast<std::uint8_t>(ts >> (8 * i));
  b[1204] = mode;
  b[1205] = product;
  return b;
}

}  // namespace

TEST_CASE("vlp16: every field of vlp16-go packet.bin") {
  const auto b = packet_bin();
  DataPacket p;
  Vlp16Counters c;
  REQUIRE(parse(b, &p, &c));
  CHECK(p.timestamp_us == 0x9eea6b9bu);  // data README: timestamp field 0x9eea6b9b
  CHECK(p.timestamp_us == 2666163099u);  // 44 min 26.163 s past the hour
  CHECK(p.mode == ReturnMode::kStrongest);  // factory bytes 0x37 0x22
  CHECK(p.product == 0x22);
  CHECK_FALSE(p.dual());
  CHECK(p.bytes == b.data());
  // Block azimuths (written out from the bytes) and their advances; the last repeats the one before.
  const std::uint16_t az[12] = {10342, 10382, 10422, 10462, 10502, 10542, 10582, 10621, 10661, 10700, 10741, 10781};
  const std::uint16_t step[12] = {40, 40, 40, 40, 40, 40, 39, 40, 39, 41, 40, 40};
  for (std::size_t k = 0; k < 12; ++k) {
    INFO("block " << k);
    CHECK(b[k * 100] == 0xFF);
    CHECK(b[k * 100 + 1] == 0xEE);
    CHECK(p.azimuth_cdeg[k] == az[k]);
    CHECK(p.azimuth_cdeg[k] == le16(b, k * 100 + 2));
    CHECK(p.step_cdeg[k] == step[k]);
  }
  CHECK(p.span_cdeg() == 10781 - 10342 + 40);
  CHECK(p.period_ns() == 1327104);
  // Channel records: a few written out, and every one against a byte-level read.
  const std::uint16_t b0_raw[32] = {0, 767, 0, 784, 0, 684, 0, 700, 0, 701, 702, 712, 681, 709, 707, 729,
                                    0, 783, 0, 782, 0, 684, 0, 708, 0, 698, 0, 710, 693, 726, 710, 723};
  const std::uint8_t b0_refl[32] = {2, 3, 3, 75, 2, 57, 3, 56, 1, 69, 0, 87, 35, 50, 29, 74,
                                    2, 7, 2, 70, 4, 61, 3, 65, 2, 56, 3, 62, 38, 57, 24, 50};
  int nonzero = 0;
  for (std::size_t k = 0; k < 12; ++k)
    for (std::size_t ch = 0; ch < 32; ++ch)
      if (le16(b, k * 100 + 4 + 3 * ch)) ++nonzero;
  CHECK(nonzero == 262);
  int seen = 0;
  std::size_t last_block = 99;
  for_each_return(
      p, [&](const BlockInfo& bi) { last_block = bi.index; return true; },
      [&](const Return& r) {
        ++seen;
        if (last_block == 0) {
          const std::size_t ch = static_cast<std::size_t>(r.laser) + (r.t_us - p.timestamp_us >= 55 ? 16 : 0);
          CHECK(r.raw_distance == b0_raw[ch]);
          CHECK(r.reflectivity == b0_refl[ch]);
        }
        CHECK(r.kind == ReturnKind::kStrongest);
      });
  CHECK(seen == 262);
  // Block 11, channel 1: 838 x 2 mm, reflectivity 56.
  CHECK(le16(b, 1104 + 3) == 838);
  CHECK(b[1104 + 5] == 56);
}

TEST_CASE("vlp16: interpolated azimuth and firing time match a double-precision reference") {
  const auto payloads = lxgtest::data_payloads(lxgtest::kGoPcap);
  REQUIRE(payloads.size() == 1000);
  Vlp16Counters c;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < payloads.size(); i += 37) {
    const auto& b = payloads[i];
    DataPacket p;
    REQUIRE(parse(b, &p, &c));
    std::size_t blk = 0;
    std::size_t ch_in_block = 0;
    for_each_return(
        p, [&](const BlockInfo& bi) { blk = bi.index; ch_in_block = 0; return true; },
        [&](const Return& r) {
          // Reference: find the channel from the bytes (next non-zero record of the block).
          while (le16(b, blk * 100 + 4 + 3 * ch_in_block) == 0) ++ch_in_block;
          const std::size_t ch = ch_in_block++;
          const double az_b = le16(b, blk * 100 + 2);
          const double next = blk < 11 ? le16(b, (blk + 1) * 100 + 2) : le16(b, 1102);
          double stepd = blk < 11 ? next - az_b : le16(b, 1102) - le16(b, 1002);
          if (stepd < 0) stepd += 36000;
          const double offset_us = (ch / 16) * 55.296 + (ch % 16) * 2.304;
          const double az = std::fmod(az_b + stepd * offset_us / 110.592, 36000.0);
          CHECK(std::fabs(r.azimuth_cdeg - az) <= 0.5 + 1e-6);
          const double t = p.timestamp_us + (2 * blk + ch / 16) * 55.296 + (ch % 16) * 2.304;
          CHECK(std::fabs(r.t_us - t) <= 0.5 + 1e-6);
          CHECK(r.laser == ch % 16);
          CHECK(r.raw_distance == le16(b, blk * 100 + 4 + 3 * ch));
          CHECK(r.reflectivity == b[blk * 100 + 6 + 3 * ch]);
          ++checked;
        });
  }
  CHECK(checked > 5000);
}

TEST_CASE("vlp16: the azimuth delta table is interpolate_delta_cdeg for every step and channel") {
  for (std::uint16_t step = 0; step <= kMaxBlockStepCdeg; ++step)
    for (std::size_t ch = 0; ch < kChannelsPerBlock; ++ch) {
      INFO("step " << step << " channel " << ch);
      REQUIRE(kAzimuthDeltas.cdeg[step][ch] == interpolate_delta_cdeg(step, ch));
      // and the rounded step * (firing slot / 48), written out
      const std::uint32_t slot = (ch / 16) * 24 + ch % 16;
      REQUIRE(kAzimuthDeltas.cdeg[step][ch] == (step * slot * 2 + 48) / 96);
    }
}

TEST_CASE("vlp16: firing times wrap at the hour; interpolation wraps at 36000") {
  auto b = synthetic(35990, 40, 3599999000u);
  DataPacket p;
  Vlp16Counters c;
  REQUIRE(parse(b, &p, &c));
  std::uint32_t max_t = 0, min_t = UINT32_MAX;
  bool saw_wrap_az = false;
  for_each_return(p, [](const BlockInfo&) { return true; }, [&](const Return& r) {
    CHECK(r.t_us < kLidarHourUs);
    CHECK(r.azimuth_cdeg < 36000);
    max_t = std::max(max_t, r.t_us);
    min_t = std::min(min_t, r.t_us);
    if (r.azimuth_cdeg < 100) saw_wrap_az = true;
  });
  CHECK(min_t < 400);  // the last firings are past the hour: 1306 us after 3599999000
  CHECK(max_t >= 3599999000u);
  CHECK(saw_wrap_az);
}

TEST_CASE("vlp16: dual return merges identical records and labels the others") {
  auto b = synthetic(1000, 20, 5000, 0x39);
  // Pair 0 (blocks 0 and 1): channel 0 identical; channel 1 odd differs with higher
  // reflectivity (strongest); channel 2 odd differs with lower reflectivity (second); channel 3
  // only the odd block has a return; channel 4 only the even one.
  auto set = [&](std::size_t blk, std::size_t ch, std::uint16_t raw, std::uint8_t refl) {
    b[blk * 100 + 4 + 3 * ch] = static_cast<std::uint8_t>(raw);
    b[blk * 100 + 5 + 3 * ch] = static_cast<std::uint8_t>(raw >> 8);
    b[blk * 100 + 6 + 3 * ch] = refl;
  };
  for (std::size_t blk = 0; blk < 12; ++blk)
    for (std::size_t ch = 0; ch < 32; ++ch) set(blk, ch, 0, 0);
  set(0, 0, 500, 10), set(1, 0, 500, 10);
  set(0, 1, 600, 10), set(1, 1, 400, 90);
  set(0, 2, 700, 80), set(1, 2, 300, 20);
  set(1, 3, 800, 5);
  set(0, 4, 900, 5);
  DataPacket p;
  Vlp16Counters c;
  REQUIRE(parse(b, &p, &c));
  REQUIRE(p.dual());
  CHECK(p.step_cdeg[0] == 20);
  CHECK(p.step_cdeg[1] == 20);
  CHECK(p.period_ns() == 663552);
  std::vector<Return> got;
  int blocks = 0;
  for_each_return(p, [&](const BlockInfo&) { ++blocks; return true; }, [&](const Return& r) { got.push_back(r); });
  CHECK(blocks == 6);
  REQUIRE(got.size() == 7);
  CHECK((got[0].raw_distance == 500 && got[0].kind == ReturnKind::kLastAndStrongest));
  CHECK((got[1].raw_distance == 600 && got[1].kind == ReturnKind::kLast));
  CHECK((got[2].raw_distance == 400 && got[2].kind == ReturnKind::kStrongest));
  CHECK((got[3].raw_distance == 700 && got[3].kind == ReturnKind::kLast));
  CHECK((got[4].raw_distance == 300 && got[4].kind == ReturnKind::kSecond));
  CHECK((got[5].raw_distance == 800 && got[5].kind == ReturnKind::kStrongest));
  CHECK((got[6].raw_distance == 900 && got[6].kind == ReturnKind::kLast));
  for (const auto& r : got) CHECK(r.t_us == 5000 + static_cast<std::uint32_t>(std::lround(r.laser * 2.304)));
}

TEST_CASE("vlp16: malformed data packets are rejected and counted by reason") {
  const auto good = packet_bin();
  Vlp16Counters c;
  DataPacket p;
  auto expect = [&](const std::vector<std::uint8_t>& b, Vlp16Drop reason) {
    Vlp16Counters local;
    INFO("expected " << kVlp16DropNames[static_cast<int>(reason)]);
    CHECK_FALSE(parse(b, &p, &local));
    CHECK(local.dropped[reason] == 1);
    CHECK(local.dropped.total() == 1);
  };
  for (std::size_t n : {0u, 1u, 1205u, 1207u, 1248u, 2048u}) {
    std::vector<std::uint8_t> b(good);
    b.resize(n, 0);
    expect(b, Vlp16Drop::kBadSize);
  }
  for (std::size_t k = 0; k < 12; ++k) {
    auto b = good;
    b[k * 100 + (k % 2)] ^= 0x10;
    expect(b, Vlp16Drop::kBadBlockFlag);
  }
  for (std::uint16_t az : {36001, 40000, 65535}) {
    auto b = good;
    b[502] = static_cast<std::uint8_t>(az), b[503] = static_cast<std::uint8_t>(az >> 8);
    expect(b, Vlp16Drop::kBadAzimuth);
  }
  {
    auto b = good;  // block 5 jumps ahead by 3 deg
    const std::uint16_t az = 10542 + 300;
    b[502] = static_cast<std::uint8_t>(az), b[503] = static_cast<std::uint8_t>(az >> 8);
    expect(b, Vlp16Drop::kAzimuthJump);
  }
  {
    auto b = good;  // goes backwards
    b[702] = b[602], b[703] = b[603];
    b[602] = static_cast<std::uint8_t>(10500 & 0xFF), b[603] = static_cast<std::uint8_t>(10500 >> 8);
    expect(b, Vlp16Drop::kAzimuthJump);
  }
  {
    auto b = good;
    b[1204] = 0x39;  // dual, but pairs have two azimuths
    expect(b, Vlp16Drop::kDualPairMismatch);
  }
  for (std::uint8_t mode : {0x00, 0x36, 0x3A, 0xFF}) {
    auto b = good;
    b[1204] = mode;
    expect(b, Vlp16Drop::kBadReturnMode);
  }
  {
    auto b = good;
    const std::uint32_t ts = 3600000000u;
    for (int i = 0; i < 4; ++i) b[1200 + i] = static_cast<std::uint8_t>(ts >> (8 * i));
    expect(b, Vlp16Drop::kBadTimestamp);
  }
  CHECK(c.dropped.total() == 0);
}

TEST_CASE("vlp16: azimuth 36000 is the same direction as 0") {
  auto b = synthetic(35960, 40, 1000);  // block 1 at 36000
  b[102] = static_cast<std::uint8_t>(36000 & 0xFF), b[103] = static_cast<std::uint8_t>(36000 >> 8);
  DataPacket p;
  Vlp16Counters c;
  REQUIRE(parse(b, &p, &c));
  CHECK(p.azimuth_cdeg[1] == 0);
  CHECK(p.step_cdeg[0] == 40);
  CHECK(p.step_cdeg[1] == 40);
  // The veloview capture has one such block and decodes without a rejection.
  std::size_t found = 0;
  Vlp16Counters vc;
  for (const auto& pl : lxgtest::data_payloads(lxgtest::kVeloview)) {
    for (std::size_t k = 0; k < 12; ++k)
      if (le16(pl, k * 100 + 2) == 36000) ++found;
    DataPacket q;
    CHECK(parse(pl, &q, &vc));
  }
  CHECK(found == 1);
  CHECK(vc.dropped.total() == 0);
}

TEST_CASE("vlp16: random payloads never crash and are always counted") {
  std::mt19937 rng(99);
  Vlp16Counters c;
  const auto good = packet_bin();
  int ok = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    std::vector<std::uint8_t> b = good;
    if (i % 3 == 0) {
      b.resize(rng() % 1400);
      for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    } else {
      for (int k = 0; k < 1 + i % 5; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    }
    DataPacket p;
    if (parse(b, &p, &c)) {
      ++ok;
      int returns = 0;
      bool sane = true;
      for_each_return(p, [](const BlockInfo&) { return true; }, [&](const Return& r) {
        ++returns;
        sane = sane && r.azimuth_cdeg < 36000 && r.t_us < kLidarHourUs && r.laser < 16 && r.raw_distance != 0;
      });
      CHECK(sane);
      CHECK(returns <= 384);
    }
  }
  CHECK(ok + c.dropped.total() == static_cast<std::uint32_t>(n));
  CHECK(ok > 0);
}

// --- model identification -------------------------------------------------------------------

namespace {
struct IdOutcome {
  IdState state;
  Model model;
  std::string reason;
  std::size_t packets_to_decide;
};
IdOutcome identify(const std::vector<std::vector<std::uint8_t>>& payloads) {
  ModelIdentifier id;
  Vlp16Counters c;
  std::size_t n = 0;
  for (const auto& b : payloads) {
    DataPacket p;
    if (!parse(b, &p, &c)) continue;
    ++n;
    if (id.observe(p) != IdState::kPending) break;
  }
  return {id.state(), id.model(), id.reason(), n};
}
}  // namespace

TEST_CASE("vlp16: identification of every real capture") {
  struct Case {
    std::string path;
    Model model;
    std::size_t packets;  // 0x22: the first packet decides; 0x21: the second (period)
  };
  const Case cases[] = {{lxgtest::kVeloview, Model::kVlp16, 2}, {lxgtest::kMrpt, Model::kVlp16, 1},
                        {lxgtest::kRustExample, Model::kVlp16, 1}, {lxgtest::kRustVlp16, Model::kVlp16, 2},
                        {lxgtest::kNebula, Model::kVlp16, 1},      {lxgtest::kGoPcap, Model::kVlp16, 1}};
  for (const auto& c : cases) {
    INFO(c.path);
    auto o = identify(lxgtest::data_payloads(c.path));
    CHECK(o.state == IdState::kKnown);
    CHECK(o.model == c.model);
    CHECK(o.packets_to_decide == c.packets);
    CHECK(o.reason == "ok");
  }
}

TEST_CASE("vlp16: HDL-32E and VLP-32C captures are refused with the reason") {
  auto h1 = identify(lxgtest::data_payloads(lxgtest::kHdl32eMrpt));
  CHECK(h1.state == IdState::kRefused);
  CHECK(h1.model == Model::kHdl32e);
  CHECK(h1.reason.find("HDL-32E") != std::string::npos);
  CHECK(h1.reason.find("553 us") != std::string::npos);
  CHECK(h1.packets_to_decide == 2);
  auto h2 = identify(lxgtest::data_payloads(lxgtest::kHdl32eRust));
  CHECK(h2.state == IdState::kRefused);
  CHECK(h2.model == Model::kHdl32e);
  auto v = identify(lxgtest::data_payloads(lxgtest::kVlp32c));
  CHECK(v.state == IdState::kRefused);
  CHECK(v.model == Model::kVlp32c);
  CHECK(v.reason.find("VLP-32C") != std::string::npos);
  CHECK(v.packets_to_decide == 1);
}

TEST_CASE("vlp16: the 0x21 detector on synthetic streams") {
  Vlp16Counters c;
  auto feed = [&](ModelIdentifier& id, const std::vector<std::uint8_t>& b) {
    DataPacket p;
    REQUIRE(parse(b, &p, &c));
    return id.observe(p);
  };
  {  // VLP-16 period and agreeing layout: known on the second packet
    ModelIdentifier id;
    CHECK(feed(id, synthetic(0, 40, 1000, 0x37, 0x21)) == IdState::kPending);
    CHECK(id.reason() != std::string("ok"));
    CHECK(feed(id, synthetic(480, 40, 2327, 0x37, 0x21)) == IdState::kKnown);
    CHECK(id.model() == Model::kVlp16);
    CHECK(id.measured_period_us() == 1327);
  }
  {  // across the hour wrap
    ModelIdentifier id;
    feed(id, synthetic(0, 40, 3599999500u, 0x37, 0x21));
    CHECK(feed(id, synthetic(480, 40, 827, 0x37, 0x21)) == IdState::kKnown);
  }
  {  // dual-return VLP-16: 664 us
    ModelIdentifier id;
    feed(id, synthetic(0, 40, 1000, 0x39, 0x21));
    CHECK(feed(id, synthetic(240, 40, 1664, 0x39, 0x21)) == IdState::kKnown);
  }
  {  // HDL-32E timing: refused
    ModelIdentifier id;
    feed(id, synthetic(0, 16, 1000, 0x37, 0x21));
    CHECK(feed(id, synthetic(192, 16, 1553, 0x37, 0x21)) == IdState::kRefused);
    CHECK(id.model() == Model::kHdl32e);
  }
  {  // VLP-16 period but HDL-32E-like layout (c and c+16 disagree): stays pending, then refused
    auto odd = [](std::vector<std::uint8_t> b) {
      for (std::size_t k = 0; k < 12; ++k)
        for (std::size_t ch = 16; ch < 32; ++ch) b[k * 100 + 5 + 3 * ch] = 0x30;  // +12288 units
      return b;
    };
    ModelIdentifier id;
    std::uint32_t ts = 1000;
    IdState st = IdState::kPending;
    std::size_t n = 0;
    for (; n < 40 && st == IdState::kPending; ++n, ts += 1327) st = feed(id, odd(synthetic(0, 40, ts, 0x37, 0x21)));
    CHECK(st == IdState::kRefused);
    CHECK(n == ModelIdentifier::kMaxPendingPackets);
    CHECK(std::string(id.reason()).find("cannot identify") != std::string::npos);
  }
  {  // irregular period, then a good pair: known
    ModelIdentifier id;
    feed(id, synthetic(0, 40, 1000, 0x37, 0x21));
    CHECK(feed(id, synthetic(480, 40, 9000, 0x37, 0x21)) == IdState::kPending);
    CHECK(feed(id, synthetic(960, 40, 10327, 0x37, 0x21)) == IdState::kKnown);
  }
  {  // unknown product byte, then a change of product re-identifies
    ModelIdentifier id;
    CHECK(feed(id, synthetic(0, 40, 1000, 0x37, 0x31)) == IdState::kRefused);
    CHECK(id.model() == Model::kOther);
    CHECK(feed(id, synthetic(0, 40, 2327, 0x37, 0x24)) == IdState::kKnown);
    CHECK(id.model() == Model::kPuckHiRes);
  }
}

// --- position packets -----------------------------------------------------------------------

TEST_CASE("vlp16: position packets of the MRPT capture, at the offsets found in its bytes") {
  std::vector<std::vector<std::uint8_t>> pos;
  std::vector<std::uint32_t> data_ts;
  for (auto& d : lxgtest::datagrams(lxgtest::kMrpt)) {
    if (d.kind == PayloadKind::kPosition) pos.push_back(d.payload);
    else data_ts.push_back(static_cast<std::uint32_t>(d.payload[1200] | d.payload[1201] << 8 | d.payload[1202] << 16 | d.payload[1203] << 24));
  }
  REQUIRE(pos.size() == 57);
  const auto& b = pos[0];
  // Bytes 0..197 are zero; 198..201 timestamp; 202 PPS; 203..205 zero; NMEA from 206.
  for (std::size_t i = 0; i < 198; ++i) REQUIRE(b[i] == 0);
  CHECK(b[198] == 0x71);
  CHECK(b[199] == 0x3a);
  CHECK(b[200] == 0x83);
  CHECK(b[201] == 0x40);
  CHECK(b[202] == 2);
  CHECK(std::string(b.begin() + 206, b.begin() + 212) == "$GPRMC");
  Vlp16Counters c;
  PositionPacket p;
  REQUIRE(parse_position_packet(ByteSpan(b.data(), b.size()), &p, &c));
  CHECK(p.timestamp_us == 0x40833a71u);  // 1082342001 us = 18 min 2.342 s past the hour
  CHECK(p.pps == PpsStatus::kLocked);
  REQUIRE(p.nmea != nullptr);
  CHECK(std::string(p.nmea, p.nmea_length) ==
        "$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2E");
  CHECK(p.gprmc);
  CHECK(p.fix_valid);
  CHECK(p.utc_ms_of_day == (8u * 3600 + 18 * 60 + 2) * 1000);
  CHECK(p.date_ddmmyy == 210116);
  // The GPS time (minutes and seconds past the hour) agrees with the lidar clock.
  CHECK(p.timestamp_us / 1000000 == (p.utc_ms_of_day / 1000) % 3600);
  CHECK(data_ts.front() / 1000000 == 1082);
  for (const auto& q : pos) {
    PositionPacket pp;
    CHECK(parse_position_packet(ByteSpan(q.data(), q.size()), &pp, &c));
  }
  CHECK(c.position_packets == 58);
  CHECK(c.dropped.total() == 0);
}

TEST_CASE("vlp16: NMEA checksum and malformed position packets") {
  const char* good = "$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2E";
  CHECK(nmea_checksum_ok(good, std::strlen(good)));
  std::string lower = good;
  lower[lower.size() - 1] = 'e';
  CHECK(nmea_checksum_ok(lower.data(), lower.size()));
  std::string bad = good;
  bad[10] = '9';
  CHECK_FALSE(nmea_checksum_ok(bad.data(), bad.size()));
  for (const char* t : {"", "$", "$*", "$GP*0", "GPRMC*00", "$GPRMC,1*4G", "$GPRMC*2E1"})
    CHECK_FALSE(nmea_checksum_ok(t, std::strlen(t)));

  auto make = [](const std::string& nmea, std::uint8_t pps = 2) {
    std::vector<std::uint8_t> b(512, 0);
    b[198] = 1;
    b[202] = pps;
    std::memcpy(b.data() + 206, nmea.data(), std::min<std::size_t>(nmea.size(), 306));
    return b;
  };
  auto run = [](const std::vector<std::uint8_t>& b, Vlp16Counters* c) {
    PositionPacket p;
    return parse_position_packet(ByteSpan(b.data(), b.size()), &p, c).is_ok();
  };
  Vlp16Counters c;
  CHECK(run(make(std::string(good) + "\r\n"), &c));
  CHECK(run(make(""), &c));  // no GPS: empty sentence
  CHECK(run(make("$GPGGA,1*4B\r\n"), &c));  // another sentence, checksum right: kept, not RMC
  CHECK_FALSE(run(make(bad + "\r\n"), &c));
  CHECK(c.dropped[Vlp16Drop::kBadNmeaChecksum] == 1);
  CHECK_FALSE(run(make(std::string(200, 'A')), &c));
  CHECK_FALSE(run(make("GPRMC,no dollar*00\r\n"), &c));
  CHECK(c.dropped[Vlp16Drop::kBadNmea] == 2);
  CHECK_FALSE(run(make(std::string(good) + "\r\n", 4), &c));
  CHECK(c.dropped[Vlp16Drop::kBadPps] == 1);
  auto big = make(good);
  big.push_back(0);
  CHECK_FALSE(run(big, &c));
  CHECK(c.dropped[Vlp16Drop::kBadPositionSize] == 1);
  auto late = make(good);
  late[198] = 0, late[199] = 0x10, late[200] = 0x9F, late[201] = 0xD6;  // 3.6e9 + 1000
  CHECK_FALSE(run(late, &c));
  CHECK(c.dropped[Vlp16Drop::kBadTimestamp] == 1);
  CHECK(c.position_packets == 3);
}
