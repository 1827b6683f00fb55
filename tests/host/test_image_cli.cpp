// `lxguard image OP` on PGM files: outputs equal the library (and, through the golden files,
// OpenCV); bad files and options fail with a reason naming them.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "lxguard/image/ccl.h"
#include "lxguard/image/dilate.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "tests/golden.h"
#include "tests/host/cli_helpers.h"
#include "tools/lib/pgm.h"

using lxg::tools::PgmImage;

namespace {
const std::string kLxguard = std::string(LXG_BUILD_DIR) + "/host/lxguard";

using lxg::test::Ran;
using lxg::test::run;

std::string temp_dir() {
  static std::string dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/lxg-image-cli-XXXXXX";
    dir = mkdtemp(tmpl);
  }
  return dir;
}
std::string path(const std::string& name) { return temp_dir() + "/" + name; }

void write_bytes(const std::string& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}
std::string save(const std::string& name, const PgmImage& img) {
  std::string err;
  REQUIRE(lxg::tools::write_pgm(path(name), img, &err));
  return path(name);
}
PgmImage load(const std::string& p) {
  PgmImage img;
  std::string err;
  INFO(err);
  REQUIRE(lxg::tools::read_pgm(p, &img, &err));
  return img;
}
PgmImage random_pgm(std::mt19937& rng, int w, int h, bool sparse) {
  PgmImage img(w, h);
  for (auto& p : img.pixels) p = static_cast<std::uint8_t>(sparse ? (rng() % 30 == 0 ? 34 * (1 + rng() % 4) : 0) : rng());
  return img;
}
}  // namespace

TEST_CASE("pgm: parse, comments, round trip, and refusals") {
  PgmImage img;
  std::string err;
  const std::string good = "P5\n# a comment\n3 2 # another\n255\n\x01\x02\x03\x04\x05\x06";
  REQUIRE(lxg::tools::parse_pgm(std::vector<std::uint8_t>(good.begin(), good.end()), "g.pgm", &img, &err));
  CHECK(img.width == 3);
  CHECK(img.height == 2);
  CHECK(img.pixels == std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6});
  PgmImage back;
  REQUIRE(lxg::tools::parse_pgm(lxg::tools::encode_pgm(img), "r.pgm", &back, &err));
  CHECK(back.pixels == img.pixels);
  const std::pair<std::string, std::string> bad[] = {
      {"", "not a PGM"},           {"P6\n1 1\n255\n\x00\x00\x00", "not a greyscale PGM"},
      {"P2\n1 1\n255\n0", "ASCII"}, {"P5\n1 1\n65535\n\x00\x00", "maxval 65535"},
      {"P5\n2 2\n255\n\x00", "truncated"}, {"P5\n0 2\n255\n", "empty"}, {"P5\nx 2\n255\n", "bad PGM header"}};
  for (const auto& [bytes, why] : bad) {
    INFO(why);
    CHECK_FALSE(lxg::tools::parse_pgm(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), "b.pgm", &img, &err));
    CHECK(err.find("b.pgm") != std::string::npos);
    CHECK(err.find(why) != std::string::npos);
  }
}

TEST_CASE("image cli: gaussian, absdiff, threshold, dilate equal the library") {
  std::mt19937 rng(51);
  static lxg::GaussianScratch gs;
  static lxg::DilateScratch ds;
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{157, 161}, std::pair{9, 40}}) {
    const PgmImage a = random_pgm(rng, w, h, false), b = random_pgm(rng, w, h, true);
    const std::string pa = save("a.pgm", a), pb = save("b.pgm", b), out = path("out.pgm");
    PgmImage want(w, h);

    REQUIRE(run(kLxguard + " image gaussian " + pb + " " + out).status == 0);
    REQUIRE(lxg::gaussian11(b.view(), want.view(), &gs).is_ok());
    CHECK(load(out).pixels == want.pixels);

    REQUIRE(run(kLxguard + " image absdiff " + pa + " " + pb + " " + out).status == 0);
    REQUIRE(lxg::absdiff(a.view(), b.view(), want.view()).is_ok());
    CHECK(load(out).pixels == want.pixels);

    REQUIRE(run(kLxguard + " image threshold --t 100 " + pa + " " + out).status == 0);
    REQUIRE(lxg::threshold(a.view(), 100, want.view()).is_ok());
    CHECK(load(out).pixels == want.pixels);

    REQUIRE(run(kLxguard + " image dilate --n 13 " + pb + " " + out).status == 0);
    REQUIRE(lxg::dilate(b.view(), want.view(), 13, &ds).is_ok());
    CHECK(load(out).pixels == want.pixels);
  }
}

TEST_CASE("image cli: contours JSON equals OpenCV's golden results") {
  std::vector<lxg::golden::Case> cases;
  std::string err;
  REQUIRE(lxg::golden::load("tests/data/golden/contours.gold", &cases, &err));
  int checked = 0;
  for (const auto& c : cases) {
    if (c.comps.size() > lxg::kMaxComponents || c.comps.empty()) continue;
    INFO(c.name);
    PgmImage img(c.images[0].width, c.images[0].height);
    img.pixels = c.images[0].pixels;
    const Ran r = run(kLxguard + " image contours " + save("c.pgm", img));
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["width"] == img.width);
    CHECK(j["overflow"] == 0);
    REQUIRE(j["components"].size() == c.comps.size());
    for (std::size_t k = 0; k < c.comps.size(); ++k) {
      const auto& jc = j["components"][k];
      const auto& g = c.comps[k];
      CHECK(jc["box"] == nlohmann::json::array({g.x, g.y, g.w, g.h}));
      CHECK(jc["pixels"] == g.pixels);
      CHECK(jc["area_x2"] == g.area_x2);
      CHECK(jc["area"].get<double>() == g.area_x2 / 2.0);
    }
    if (++checked == 12) break;
  }
  CHECK(checked == 12);
}

TEST_CASE("image cli: contours over capacity still lists, and fails") {
  PgmImage img(64, 64);
  for (int y = 0; y < 64; y += 2)
    for (int x = 0; x < 64; x += 2) img.pixels[static_cast<std::size_t>(y) * 64 + static_cast<std::size_t>(x)] = 255;
  const Ran r = run(kLxguard + " image contours " + save("many.pgm", img));
  CHECK(r.status == 1);
  CHECK(r.out.find("more than the 256 kept") != std::string::npos);
  const auto j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  CHECK(j["components"].size() == lxg::kMaxComponents);
  CHECK(j["overflow"] == 1024 - lxg::kMaxComponents);
}

TEST_CASE("image cli: raster from decoded CSV points") {
  const std::string csv = path("points.csv");
  write_bytes(csv,
              "frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return\n"
              "4,0,100,5000,0,5000,300,10,strongest\n"        // centre of the default CR
              "4,1,100,5000,0,5000,300,10,strongest\n"        // same pixel again
              "4,2,100,5000,-12500,5000,2300,10,strongest\n"  // top-left corner
              "4,3,100,5000,0,20000,300,10,strongest\n"       // y outside the CR
              "4,4,18000,5000,0,5000,300,10,strongest\n"      // behind: outside the field of view
              "4,5,100,5000,13000,5000,300,10,strongest\n"    // x outside the CR
              "5,0,100,5000,100,5000,100,10,strongest\n");    // next frame
  const std::string out = path("r.pgm");
  Ran r = run(kLxguard + " image raster --points " + csv + " " + out);
  REQUIRE(r.status == 0);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j["frame"] == 4);
  CHECK(j["frame_rows"] == 6);
  CHECK(j["drawn"] == 3);
  PgmImage img = load(out);
  REQUIRE(img.width == 160);
  REQUIRE(img.height == 160);
  auto px = [&](int x, int y) { return img.pixels[static_cast<std::size_t>(y) * 160 + static_cast<std::size_t>(x)]; };
  CHECK(px(80, 80) == 68);  // two points x colour 34
  CHECK(px(81, 80) == 68);
  CHECK(px(80, 79) == 68);
  CHECK(px(0, 0) == 34);
  CHECK(px(1, 0) == 34);
  CHECK(px(82, 80) == 0);
  // Options: another frame, colour, size, field of view covering everything.
  r = run(kLxguard + " image raster --points " + csv + " --frame 4 --fov 0,36000 --colour 100 --width 10 --height 5 " + out);
  REQUIRE(r.status == 0);
  j = nlohmann::json::parse(r.out);
  CHECK(j["drawn"] == 4);  // the point behind the sensor is now in the field of view
  img = load(out);
  CHECK(img.width == 10);
  CHECK(img.height == 5);
  CHECK(img.pixels[2 * 10 + 5] == 255);  // three points on one pixel, saturated
  r = run(kLxguard + " image raster --points " + csv + " --frame 5 --cr-x -1000,1000 --cr-z 0,1000 " + out);
  REQUIRE(r.status == 0);
  CHECK(nlohmann::json::parse(r.out)["drawn"] == 1);
}

TEST_CASE("image cli: bad input fails with a reason naming it") {
  std::mt19937 rng(52);
  const std::string a = save("ok.pgm", random_pgm(rng, 8, 8, false));
  const std::string other = save("other.pgm", random_pgm(rng, 8, 9, false));
  const std::string big = save("big.pgm", random_pgm(rng, 300, 4, false));
  write_bytes(path("trunc.pgm"), "P5\n8 8\n255\nabc");
  write_bytes(path("header.csv"), "x,y,z\n1,2,3\n");
  write_bytes(path("field.csv"), "frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return\n0,1,2,3,abc,5,6,7,s\n");
  write_bytes(path("short.csv"), "frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return\n0,1,2\n");
  const std::string out = path("x.pgm");
  const std::pair<std::string, std::string> cases[] = {
      {" image gaussian " + path("missing.pgm") + " " + out, "missing.pgm: cannot open"},
      {" image gaussian " + path("trunc.pgm") + " " + out, "trunc.pgm: truncated"},
      {" image gaussian " + big + " " + out, "300x4 is larger than the kernels take"},
      {" image gaussian " + a, "expected IN OUT"},
      {" image absdiff " + a + " " + other + " " + out, "is 8x8 but"},
      {" image threshold " + a + " " + out, "--t is required"},
      {" image threshold --t -1 " + a + " " + out, "--t: expected an integer in 0..255"},
      {" image dilate --n x " + a + " " + out, "--n: expected an integer"},
      {" image contours", "expected IN"},
      {" image raster " + out, "--points is required"},
      {" image raster --points " + path("header.csv") + " " + out, "header.csv: line 1: expected the header"},
      {" image raster --points " + path("field.csv") + " " + out, "field.csv: line 2: bad x_mm 'abc'"},
      {" image raster --points " + path("short.csv") + " " + out, "short.csv: line 2: expected 9 fields"},
      {" image raster --points " + path("field.csv") + " --cr-x 5 " + out, "--cr-x: expected MIN,MAX"},
      {" image raster --points " + path("field.csv") + " --width 300 " + out, "--width: expected an integer in 1..256"},
      {" image frobnicate", "unknown operation 'frobnicate'"},
      {" image gaussian --bogus", "unknown option '--bogus'"},
  };
  for (const auto& [args, reason] : cases) {
    INFO(args);
    const Ran r = run(kLxguard + args);
    CHECK(r.status == 2);
    CHECK(r.out.find(reason) != std::string::npos);
    CHECK(r.out.find('\n') == r.out.size() - 1);  // one line
  }
  CHECK(run(kLxguard + " image --help").status == 0);
  CHECK(run(kLxguard + " image raster --help").out.find("--fov") != std::string::npos);
}
