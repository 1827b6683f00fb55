// lxguard decode: the CSV contract, --summary on every capture, refusals and errors.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/lidar_test_data.h"

namespace {
const std::string kLxguard = std::string(LXG_BUILD_DIR) + "/host/lxguard";
struct Ran {
  int status;
  std::string out, err;
};
Ran run(const std::string& args) {
  const std::string errf = "/tmp/lxg-decode-err-" + std::to_string(getpid());
  Ran r{-1, {}, {}};
  FILE* p = popen((kLxguard + " " + args + " 2>" + errf).c_str(), "r");
  if (!p) return r;
  std::array<char, 65536> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  const auto e = lxgtest::read_file(errf);
  r.err.assign(e.begin(), e.end());
  std::remove(errf.c_str());
  return r;
}
std::map<std::string, std::string> summary(const std::string& out) {
  std::map<std::string, std::string> m;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto c = line.find(": ");
    if (c != std::string::npos) m[line.substr(0, c)] = line.substr(c + 2);
  }
  return m;
}
std::vector<std::string> split(const std::string& s, char d) {
  std::vector<std::string> v;
  std::string cur;
  for (char c : s) {
    if (c == d) {
      v.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  v.push_back(cur);
  return v;
}
}  // namespace

TEST_CASE("decode: CSV header, one row per return, frames split at the wrap") {
  const Ran r = run("decode --pcap " + lxgtest::kRustExample);
  REQUIRE(r.status == 0);
  CHECK(r.err.empty());
  std::istringstream in(r.out);
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return");
  std::size_t rows = 0, zero = 0;
  int last_frame = 0, last_az = -1;
  std::map<std::string, int> kinds;
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    REQUIRE(f.size() == 9);
    const int frame = std::stoi(f[0]), laser = std::stoi(f[1]), az = std::stoi(f[2]);
    const long dist = std::stol(f[3]);
    CHECK((laser >= 0 && laser < 16));
    CHECK((az >= 0 && az < 36000));
    if (dist == 0) ++zero;
    CHECK(dist % 2 == 0);
    CHECK((frame == last_frame || frame == last_frame + 1));
    if (frame == last_frame + 1) CHECK(az < 1000);  // a new frame starts right after the wrap
    else if (last_az >= 0) CHECK(az + 200 >= last_az);  // azimuth only advances inside a frame
    last_frame = frame, last_az = az;
    ++kinds[f[8]];
    ++rows;
  }
  CHECK(rows == 31630);  // every non-zero return of the capture (counted in test_sweep)
  CHECK(zero == 0);
  CHECK(last_frame == 1);
  CHECK(kinds.size() == 1);
  CHECK(kinds["strongest"] == 31630);
}

TEST_CASE("decode: the raw recording.bin decodes to the same CSV as its pcap") {
  const Ran a = run("decode --raw " + lxgtest::kGoRecording);
  const Ran b = run("decode --pcap " + lxgtest::kGoPcap);
  REQUIRE(a.status == 0);
  REQUIRE(b.status == 0);
  CHECK(a.out.size() > 1000000);
  CHECK(a.out == b.out);
}

TEST_CASE("decode --summary on every capture") {
  struct Case {
    std::string path, model, mode, rpm, frames, full, packets, position;
  };
  const Case cases[] = {
      {lxgtest::kVeloview, "VLP-16 (product id 0x21)", "strongest", "1199", "52", "50", "1902", "367"},
      {lxgtest::kMrpt, "VLP-16 (product id 0x22)", "strongest", "599", "5", "3", "293", "57"},
      {lxgtest::kRustExample, "VLP-16 (product id 0x22)", "strongest", "600", "2", "0", "84", "0"},
      {lxgtest::kRustVlp16, "VLP-16 (product id 0x21)", "strongest", "599", "2", "0", "84", "16"},
      {lxgtest::kNebula, "VLP-16 (product id 0x22)", "dual", "600", "5", "3", "603", "0"},
      {lxgtest::kGoPcap, "VLP-16 (product id 0x22)", "strongest", "600", "14", "12", "1000", "0"},
  };
  for (const auto& c : cases) {
    INFO(c.path);
    const Ran r = run("decode --summary --pcap " + c.path);
    REQUIRE(r.status == 0);
    auto m = summary(r.out);
    CHECK(m["model"] == c.model);
    CHECK(m["return_mode"] == c.mode);
    CHECK(m["rpm"] == c.rpm);
    CHECK(m["frames"] == c.frames);
    CHECK(m["full_rotations"] == c.full);
    CHECK(m["packets"] == c.packets);
    CHECK(m["position_packets"] == c.position);
    // Every rejection counter is listed, and all are zero on these captures.
    for (const char* k : {"net.truncated", "net.bad_ip_checksum", "net.bad_udp_checksum", "net.fragment", "net.wrong_port",
                          "vlp16.bad_size", "vlp16.bad_block_flag", "vlp16.bad_azimuth", "vlp16.unsupported_model",
                          "vlp16.bad_nmea_checksum", "capture.truncated_record", "sweep.frames_dropped"}) {
      INFO(k);
      REQUIRE(m.count(k));
      CHECK(m[k] == "0");
    }
    CHECK(m["sweep.frames"] == c.frames);
  }
  auto m = summary(run("decode --summary --pcap " + lxgtest::kMrpt).out);
  CHECK(m["pps"] == "locked");
  CHECK(m["nmea"].rfind("$GPRMC,081802.00,A,", 0) == 0);
}

TEST_CASE("decode: HDL-32E and VLP-32C captures are refused with the reason") {
  for (const std::string& p : {lxgtest::kHdl32eMrpt, lxgtest::kHdl32eRust}) {
    const Ran r = run("decode --pcap " + p);
    CHECK(r.status == 1);
    CHECK(r.err.find(p + ": refused: HDL-32E data") != std::string::npos);
    CHECK(r.out == "frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return\n");
  }
  const Ran v = run("decode --summary --pcap " + lxgtest::kVlp32c);
  CHECK(v.status == 1);
  CHECK(v.err.find("refused: VLP-32C data (product id 0x28)") != std::string::npos);
  auto m = summary(v.out);
  CHECK(m["model"] == "VLP-32C (refused) (product id 0x28)");
  CHECK(m["vlp16.unsupported_model"] == "374");
  CHECK(m["frames"] == "0");
}

TEST_CASE("decode: bad usage and bad files fail with a one-line reason") {
  auto one_line = [](const Ran& r) { return !r.err.empty() && r.err.find('\n') == r.err.size() - 1; };
  Ran r = run("decode --pcap /nonexistent.pcap");
  CHECK(r.status == 2);
  CHECK(r.err == "lxguard decode: /nonexistent.pcap: cannot open: No such file or directory\n");
  r = run("decode --pcap ../shared/data/README.md");
  CHECK(r.status == 2);
  CHECK(r.err.find("../shared/data/README.md: capture: not a pcap or pcapng file") != std::string::npos);
  CHECK(one_line(r));
  r = run("decode");
  CHECK(r.status == 2);
  CHECK(r.err.find("exactly one of --pcap F or --raw F") != std::string::npos);
  r = run("decode --pcap a --raw b");
  CHECK(r.status == 2);
  r = run("decode --pcap " + lxgtest::kMrpt + " --source-ip 1.2.3");
  CHECK(r.status == 2);
  CHECK(r.err.find("--source-ip") != std::string::npos);
  r = run("decode --pcap " + lxgtest::kMrpt + " --data-port 70000");
  CHECK(r.status == 2);
  CHECK(r.err.find("--data-port") != std::string::npos);
  r = run("decode --help");
  CHECK(r.status == 0);
  CHECK(r.out.find("frame,laser,azimuth_cdeg") != std::string::npos);
  // The MRPT sensor is 10.0.0.100: filtering on another address leaves nothing, and says so.
  r = run("decode --summary --pcap " + lxgtest::kMrpt + " --source-ip 192.168.1.201");
  CHECK(r.status == 1);
  CHECK(r.err.find("no VLP-16 data packets") != std::string::npos);
  CHECK(summary(r.out)["net.wrong_source"] == "350");
  r = run("decode --summary --pcap " + lxgtest::kMrpt + " --source-ip 10.0.0.100");
  CHECK(r.status == 0);
  CHECK(summary(r.out)["packets"] == "293");
  // A raw file of the wrong size per record, or a truncated pcap: the rest is decoded, the
  // damage reported and counted.
  const auto bytes = lxgtest::read_file(lxgtest::kMrpt);
  const std::string cut = "/tmp/lxg-decode-cut-" + std::to_string(getpid()) + ".pcap";
  {
    std::FILE* f = std::fopen(cut.c_str(), "wb");
    REQUIRE(f);
    std::fwrite(bytes.data(), 1, bytes.size() / 2 + 7, f);
    std::fclose(f);
  }
  r = run("decode --summary --pcap " + cut);
  CHECK(r.status == 0);
  CHECK(r.err.find("warning: " + cut + ": capture: pcap record cut short") != std::string::npos);
  CHECK(summary(r.out)["capture.truncated_record"] == "1");
  std::remove(cut.c_str());
}
