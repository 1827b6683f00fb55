// lxguard config: --defaults, --check (effective config or one-line reason), --blob and
// --show-blob, through the real binary.
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "tests/host/cli_helpers.h"
#include "tools/lib/config_json.h"

using lxg::test::kLxguard;
using lxg::test::run;

namespace {
using Dir = lxg::test::TempDir;
std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

TEST_CASE("config cli: --defaults prints the defaults, which --check accepts unchanged") {
  Dir d;
  const auto def = run(kLxguard + " config --defaults");
  REQUIRE(def.status == 0);
  lxg::Config c;
  std::string error;
  REQUIRE(lxg::tools::parse_config_json(def.out, &c, &error));
  CHECK(c == lxg::Config());
  const auto check = run(kLxguard + " config --check " + d.write("d.json", def.out));
  CHECK(check.status == 0);
  CHECK(check.out == def.out);
}

TEST_CASE("config cli: --check prints the effective config or one line naming the field") {
  Dir d;
  const auto ok = run(kLxguard + " config --check " + d.write("ok.json", R"({"detect": {"threshold": 7}})"));
  REQUIRE(ok.status == 0);
  CHECK(ok.out.find("\"threshold\": 7,") != std::string::npos);
  CHECK(ok.out.find("\"dilate_iterations\": 13") != std::string::npos);  // the rest: defaults

  const std::string bad = d.write("bad.json", R"({"image": {"width": 0}})");
  const auto r = run(kLxguard + " config --check " + bad);
  CHECK(r.status == 2);
  CHECK(r.out == "lxguard config: " + bad + ": image.width: must be 1..256\n");
  const auto u = run(kLxguard + " config --check " + d.write("u.json", R"({"tracker": {"gate": 5}})"));
  CHECK(u.status == 2);
  CHECK(u.out.find("tracker.gate: unknown field\n") != std::string::npos);
  // The persistence rule's fields (persistence.h): read, printed back, refused by name.
  const auto p = run(kLxguard + " config --check " +
                     d.write("p.json", R"({"detect": {"persist_points": 9, "persist_sweeps": [2, 5], "persist_edge_mm": 0}})"));
  REQUIRE(p.status == 0);
  CHECK(p.out.find("\"persist_points\": 9,") != std::string::npos);
  CHECK(p.out.find("\"persist_edge_mm\": 0,") != std::string::npos);
  // The airborne rule's (airborne.h): printed with their defaults, refused by name.
  CHECK(p.out.find("\"airborne_size_mm\": 300,") != std::string::npos);
  CHECK(p.out.find("\"airborne_height_mm\": 300}") != std::string::npos);
  const auto ab = run(kLxguard + " config --check " + d.write("ab.json", R"({"detect": {"airborne_size_mm": 2001}})"));
  CHECK(ab.status == 2);
  CHECK(ab.out.find("detect.airborne_size_mm: must be 0..2000") != std::string::npos);
  CHECK(p.out.find("\"persist_radius_mm\": 800") != std::string::npos);
  const auto pm = run(kLxguard + " config --check " + d.write("pm.json", R"({"detect": {"persist_sweeps": [5, 4]}})"));
  CHECK(pm.status == 2);
  CHECK(pm.out.find("detect.persist_sweeps: M (the first) must be 1..N\n") != std::string::npos);
  const auto pn = run(kLxguard + " config --check " + d.write("pn.json", R"({"detect": {"persist_sweeps": [3]}})"));
  CHECK(pn.status == 2);
  CHECK(pn.out.find("detect.persist_sweeps") != std::string::npos);
  const auto missing = run(kLxguard + " config --check " + d.path() + "/none.json");
  CHECK(missing.status == 2);
  CHECK(missing.out.find("none.json: cannot read") != std::string::npos);
}

TEST_CASE("config cli: --blob writes the firmware blob, --show-blob reads it back") {
  Dir d;
  const std::string cfg = d.write("site.json", R"({"image": {"width": 180, "height": 170},
      "detect": {"min_area": 1300, "area_measure": "pixels"}, "node": {"id": 12}})");
  const std::string out = d.path() + "/site.blob";
  const auto w = run(kLxguard + " config --blob " + cfg + " " + out);
  REQUIRE(w.status == 0);
  CHECK(w.out.find(std::to_string(lxg::kConfigBlobBytes) + " bytes, config blob version " + std::to_string(lxg::kConfigBlobVersion)) != std::string::npos);
  const auto blob = slurp(out);
  REQUIRE(blob.size() == lxg::kConfigBlobBytes);
  lxg::Config from_blob, from_json;
  std::string error;
  REQUIRE(lxg::decode_config_blob(lxg::ByteSpan(blob.data(), blob.size()), &from_blob));
  REQUIRE(lxg::tools::load_config_file(cfg, &from_json, &error));
  CHECK(from_blob == from_json);
  CHECK(from_blob.node.id == 12);

  const auto show = run(kLxguard + " config --show-blob " + out);
  REQUIRE(show.status == 0);
  CHECK(show.out == run(kLxguard + " config --check " + cfg).out);

  // A corrupted blob is refused with the reason.
  auto broken = blob;
  broken[80] ^= 4;
  std::ofstream(d.path() + "/broken.blob", std::ios::binary)
      .write(reinterpret_cast<const char*>(broken.data()), static_cast<std::streamsize>(broken.size()));
  const auto b = run(kLxguard + " config --show-blob " + d.path() + "/broken.blob");
  CHECK(b.status == 2);
  CHECK(b.out == "lxguard config: " + d.path() + "/broken.blob: config blob: bad CRC (corrupted)\n");
  // An invalid config writes no blob.
  const auto inv = run(kLxguard + " config --blob " + d.write("inv.json", R"({"node": {"id": 0}})") + " " +
                       d.path() + "/inv.blob");
  CHECK(inv.status == 2);
  CHECK(inv.out.find("node.id: must be 1..4294967295") != std::string::npos);
  CHECK(slurp(d.path() + "/inv.blob").empty());
}

TEST_CASE("config cli: usage errors") {
  CHECK(run(kLxguard + " config").status == 2);
  const auto two = run(kLxguard + " config --defaults --check x.json");
  CHECK(two.status == 2);
  CHECK(two.out.find("choose exactly one of") != std::string::npos);
  const auto no_out = run(kLxguard + " config --blob x.json");
  CHECK(no_out.status == 2);
  CHECK(no_out.out == "lxguard config: --blob F OUT: needs the output file OUT\n");
  CHECK(run(kLxguard + " config --defaults extra").status == 2);
  const auto help = run(kLxguard + " config --help");
  CHECK(help.status == 0);
  CHECK(help.out.find("--show-blob") != std::string::npos);
}
