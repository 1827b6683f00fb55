// lxguard replay: a capture's frames arrive one per datagram, byte for byte and in order, on a
// loopback socket; the schedule follows the recorded pace, a speed-up, a fixed rate, loops and
// a silent gap; bad input is refused with one line. Nothing here measures time: the pace is
// checked through --schedule, the sending through what arrives.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "tests/host/cli_helpers.h"
#include "tools/lib/replay.h"
#include "tools/lib/udp_recv.h"

namespace {

const std::string kPcap = "../shared/data/vlp16/rust-lidar-utils/velodyne_example.pcap";

std::vector<std::uint64_t> schedule(const std::string& options) {
  const auto r = lxg::test::run(lxg::test::kLxguard + " replay --pcap " + kPcap + " --schedule " + options);
  REQUIRE(r.status == 0);
  std::vector<std::uint64_t> at;
  std::size_t pos = 0;
  while (pos < r.out.size()) {
    const std::size_t eol = r.out.find('\n', pos);
    const std::string line = r.out.substr(pos, eol - pos);
    pos = eol == std::string::npos ? r.out.size() : eol + 1;
    unsigned long long i = 0, t = 0, n = 0;
    REQUIRE(std::sscanf(line.c_str(), "%llu %llu %llu", &i, &t, &n) == 3);
    CHECK(i == at.size());
    CHECK(n == 1248);
    at.push_back(t);
  }
  return at;
}

}  // namespace

TEST_CASE("replay: every frame of the capture arrives, byte for byte, in order") {
  std::vector<lxg::tools::ReplayFrame> frames;
  std::string error;
  REQUIRE(lxg::tools::load_capture_frames(kPcap, &frames, &error));
  REQUIRE(frames.size() == 84);
  lxg::tools::UdpReceiver rx;
  lxg::tools::Ipv4Endpoint at{};
  REQUIRE(lxg::tools::parse_endpoint("127.0.0.1:0", &at, &error, true));
  REQUIRE(rx.bind(at, &error));
  const std::string to = "127.0.0.1:" + std::to_string(rx.port());
  // Read while the replayer runs (at a modest rate): a loopback socket buffer holds only ~90
  // of these datagrams, and this test is about what is sent, not about a slow reader.
  lxg::test::Child replay(lxg::test::kLxguard + " replay --pcap " + kPcap + " --to " + to + " --rate-pps 400 --loop 2");
  std::vector<std::uint8_t> d;
  lxg::tools::Ipv4Endpoint from{};
  std::size_t got = 0;
  bool same = true;
  while (rx.receive(&d, 1000, &from, &error) == lxg::tools::UdpReceiver::Wait::kDatagram) {
    same = same && got < 2 * frames.size() && d == frames[got % frames.size()].bytes;
    ++got;
  }
  std::string line;
  REQUIRE(replay.line(&line));
  CHECK(line.rfind("replay: sent 168 frames, 209664 bytes", 0) == 0);
  CHECK(replay.finish() == 0);
  CHECK(got == 168);
  CHECK(same);
}

TEST_CASE("replay: the schedule follows the capture's pace, a speed-up, a rate, loops and gaps") {
  std::vector<lxg::tools::ReplayFrame> frames;
  std::string error;
  REQUIRE(lxg::tools::load_capture_frames(kPcap, &frames, &error));
  const std::vector<std::uint64_t> x1 = schedule("");
  REQUIRE(x1.size() == frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i)
    CHECK(x1[i] == (frames[i].timestamp_ns - frames[0].timestamp_ns + 500) / 1000);
  const std::vector<std::uint64_t> x4 = schedule("--speed 4");
  for (std::size_t i = 0; i < x1.size(); ++i) CHECK(x4[i] + 1 >= x1[i] / 4);
  for (std::size_t i = 0; i < x1.size(); ++i) CHECK(x4[i] <= x1[i] / 4 + 1);
  const std::vector<std::uint64_t> rate = schedule("--rate-pps 1000 --loop 3");
  REQUIRE(rate.size() == 3 * frames.size());
  for (std::size_t i = 0; i < rate.size(); ++i) CHECK(rate[i] == i * 1000);
  const std::vector<std::uint64_t> looped = schedule("--loop 2");
  REQUIRE(looped.size() == 2 * frames.size());
  CHECK(looped[frames.size()] > looped[frames.size() - 1]);  // the second pass comes after
  for (std::size_t i = 1; i < looped.size(); ++i) CHECK(looped[i] >= looped[i - 1]);
  const std::vector<std::uint64_t> gap = schedule("--rate-pps 1000 --gap-after 10 --gap-ms 500");
  CHECK(gap[9] == 9000);
  CHECK(gap[10] == 10000 + 500000);
  CHECK(gap[11] == 11000 + 500000);
}

TEST_CASE("replay: bad input is refused with one line") {
  lxg::test::TempDir dir;
  const std::string junk = dir.write("junk.pcap", "not a capture at all");
  const auto one_line = [](const lxg::test::Ran& r) {
    CHECK(r.status == 2);
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
    CHECK(r.out.rfind("lxguard replay: ", 0) == 0);
  };
  const std::string cmd = lxg::test::kLxguard + " replay";
  one_line(lxg::test::run(cmd + " --pcap " + junk + " --to 127.0.0.1:9"));
  one_line(lxg::test::run(cmd + " --pcap /nonexistent.pcap --to 127.0.0.1:9"));
  one_line(lxg::test::run(cmd + " --pcap " + kPcap + " --to nowhere"));
  one_line(lxg::test::run(cmd + " --pcap " + kPcap));
  one_line(lxg::test::run(cmd + " --to 127.0.0.1:9"));
  one_line(lxg::test::run(cmd + " --pcap " + kPcap + " --to 127.0.0.1:9 --speed 0"));
  one_line(lxg::test::run(cmd + " --pcap " + kPcap + " --to 127.0.0.1:9 --speed 2 --rate-pps 10"));
  one_line(lxg::test::run(cmd + " --pcap " + kPcap + " --to 127.0.0.1:9 --loop 0"));
  // A capture cut off inside a record.
  const auto r = lxg::test::run("head -c 5000 " + kPcap + " > " + dir.path() + "/cut.pcap");
  REQUIRE(r.status == 0);
  const auto cut = lxg::test::run(cmd + " --pcap " + dir.path() + "/cut.pcap --to 127.0.0.1:9");
  one_line(cut);
  CHECK(cut.out.find("cut.pcap") != std::string::npos);
}
