// lxguard render: valid PNGs of the right size whose stages are consistent with each other by
// the kernels' definitions (threshold = threshold(absdiff(gaussian(projection), background)),
// dilated = dilate(threshold)), boxes and labels on the overview, and the refusals.
#include <catch2/catch.hpp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include <fstream>
#include <string>
#include <vector>

#include "lxguard/image/dilate.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "tests/host/cli_helpers.h"
#include "tests/host/sim_capture.h"
#include "tools/lib/labels.h"

using lxg::test::kLxguard;
using lxg::test::run;

namespace {

struct Png {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> px;
};

Png load_png(const std::string& path) {
  Png p;
  unsigned char* data = stbi_load(path.c_str(), &p.width, &p.height, &p.channels, 0);
  INFO(path);
  REQUIRE(data != nullptr);
  p.px.assign(data, data + static_cast<std::size_t>(p.width) * p.height * p.channels);
  stbi_image_free(data);
  return p;
}

// The PNG header alone: signature, IHDR width, height, bit depth and colour type.
void check_png_header(const std::string& path, int width, int height, int colour_type) {
  std::ifstream f(path, std::ios::binary);
  std::vector<unsigned char> h(26);
  f.read(reinterpret_cast<char*>(h.data()), 26);
  REQUIRE(f.gcount() == 26);
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  CHECK(std::equal(sig, sig + 8, h.begin()));
  CHECK(std::string(h.begin() + 12, h.begin() + 16) == "IHDR");
  auto be32 = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  CHECK(be32(16) == width);
  CHECK(be32(20) == height);
  CHECK(h[24] == 8);
  CHECK(h[25] == colour_type);  // 0 grey, 2 RGB
}

// Undoes the nearest-neighbour upscaling after checking that every block is uniform.
std::vector<std::uint8_t> downscale(const Png& p, int scale) {
  const int w = p.width / scale, h = p.height / scale;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h);
  bool uniform = true;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const std::uint8_t v = p.px[static_cast<std::size_t>(y) * p.width + x];
      std::uint8_t& o = out[static_cast<std::size_t>(y / scale) * w + x / scale];
      if (x % scale == 0 && y % scale == 0) o = v;
      else uniform = uniform && o == v;
    }
  CHECK(uniform);
  return out;
}

lxg::ConstImageView view(const std::vector<std::uint8_t>& px, int w, int h) {
  return lxg::ConstImageView(px.data(), static_cast<std::uint16_t>(w), static_cast<std::uint16_t>(h),
                             static_cast<std::size_t>(w));
}

// The labelled frame with the most targets.
std::uint32_t busiest_frame(const std::string& labels_path) {
  std::vector<lxg::tools::LabelFrame> labels;
  std::string error;
  REQUIRE(lxg::tools::read_labels(labels_path, &labels, &error));
  std::uint32_t best = 0;
  std::size_t most = 0;
  for (const auto& l : labels)
    if (l.targets.size() > most) {
      most = l.targets.size();
      best = l.frame;
    }
  REQUIRE(most > 0);
  return best;
}

std::size_t count_colour(const Png& p, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < p.px.size(); i += 3) n += p.px[i] == r && p.px[i + 1] == g && p.px[i + 2] == b;
  return n;
}

}  // namespace

TEST_CASE("render: seven PNGs of the scaled size, stages consistent with the kernels, boxes drawn") {
  const auto& cap = lxg::test::busy60();
  const std::uint32_t frame = busiest_frame(cap.labels);
  const std::string dir = std::string(LXG_BUILD_DIR) + "/test-render-out";
  std::system(("rm -rf '" + dir + "'").c_str());
  const int scale = 3;
  // The paper's chain, stage by stage (the default, learned mode, projects the foreground only).
  const std::string golden = std::string(LXG_BUILD_DIR) + "/test-render-golden.json";
  std::ofstream(golden) << R"({"background": {"mode": "golden"}})";
  const auto r = run(kLxguard + " render --pcap " + cap.pcap + " --labels " + cap.labels + " --frame " +
                     std::to_string(frame) + " --out " + dir + " --scale " + std::to_string(scale) +
                     " --config " + golden);
  INFO(r.out);
  REQUIRE(r.status == 0);
  const std::string stem = dir + "/frame" + std::to_string(frame) + "-";
  const char* names[] = {"1-projection", "2-smoothed", "3-background", "4-difference", "5-threshold", "6-dilated",
                         "7-overview"};
  for (const char* n : names) {
    CHECK(r.out.find(stem + n + ".png") != std::string::npos);  // every file is named
    check_png_header(stem + n + ".png", 160 * scale, 160 * scale, std::string(n) == "7-overview" ? 2 : 0);
  }
  std::vector<std::vector<std::uint8_t>> img;
  for (int i = 0; i < 6; ++i) {
    const Png p = load_png(stem + names[i] + ".png");
    REQUIRE(p.channels == 1);
    img.push_back(downscale(p, scale));
  }
  const auto& projection = img[0];
  std::size_t lit = 0;
  for (std::uint8_t v : projection) lit += v != 0;
  CHECK(lit > 1000);  // a few thousand CR points drawn as crosses

  // Smoothed, difference (x8 gain), threshold (9) and dilated (13) follow from the projection
  // and the background by the kernels' definitions.
  std::vector<std::uint8_t> smoothed(projection.size()), diff(projection.size()), mask(projection.size()),
      dilated(projection.size());
  auto gs = std::make_unique<lxg::GaussianScratch>();
  auto ds = std::make_unique<lxg::DilateScratch>();
  const lxg::ImageView sv{smoothed.data(), 160, 160, 160}, dv{diff.data(), 160, 160, 160},
      mv{mask.data(), 160, 160, 160}, dlv{dilated.data(), 160, 160, 160};
  REQUIRE(lxg::gaussian11(view(projection, 160, 160), sv, gs.get()).is_ok());
  CHECK(smoothed == img[1]);
  REQUIRE(lxg::absdiff(sv, view(img[2], 160, 160), dv).is_ok());
  std::vector<std::uint8_t> gained(diff.size());
  for (std::size_t i = 0; i < diff.size(); ++i) gained[i] = static_cast<std::uint8_t>(std::min(255, diff[i] * 8));
  CHECK(gained == img[3]);
  REQUIRE(lxg::threshold(dv, 9, mv).is_ok());
  CHECK(mask == img[4]);
  REQUIRE(lxg::dilate(view(mask, 160, 160), dlv, 13, ds.get()).is_ok());
  CHECK(dilated == img[5]);
  std::size_t set = 0;
  for (std::uint8_t v : img[5]) set += v == 255;
  CHECK(set > 0);

  const Png overview = load_png(stem + "7-overview.png");
  REQUIRE(overview.channels == 3);
  CHECK(count_colour(overview, 40, 255, 40) > 0);  // kept boxes and IDs
  CHECK(count_colour(overview, 255, 210, 0) > 0);  // labelled targets
  CHECK(r.out.find("objects kept") != std::string::npos);
}

TEST_CASE("render: a given background lets frame 0 be drawn; scale 1 is the image size") {
  const auto& cap = lxg::test::busy60();
  const std::string dir = std::string(LXG_BUILD_DIR) + "/test-render-bg";
  const std::string bg = std::string(LXG_BUILD_DIR) + "/test-render-bg.pgm";
  {
    std::ofstream f(bg, std::ios::binary);
    f << "P5\n120 90\n255\n" << std::string(120 * 90, '\0');
  }
  const std::string cfg = std::string(LXG_BUILD_DIR) + "/test-render-bg.json";
  std::ofstream(cfg) << R"({"image":{"width":120,"height":90}})";
  const auto r = run(kLxguard + " render --pcap " + cap.pcap + " --frame 0 --background " + bg + " --config " + cfg +
                     " --out " + dir + " --scale 1");
  INFO(r.out);
  REQUIRE(r.status == 0);
  check_png_header(dir + "/frame0-1-projection.png", 120, 90, 0);
  check_png_header(dir + "/frame0-7-overview.png", 120, 90, 2);
  // With an empty background everything the frame shows is a difference.
  const Png bgimg = load_png(dir + "/frame0-3-background.png");
  CHECK(std::all_of(bgimg.px.begin(), bgimg.px.end(), [](std::uint8_t v) { return v == 0; }));
}

TEST_CASE("render: refusals") {
  const auto& cap = lxg::test::busy60();
  const std::string base = kLxguard + " render --pcap " + cap.pcap + " --out " + std::string(LXG_BUILD_DIR) + "/test-render-x";
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{{" --frame 999", "no frame 999 (the capture has 60 frames)"},
                                         {" --frame 3", "still calibrating"},
                                         {" --frame 10 --scale 0", "--scale"},
                                         {"", "--frame N"}}) {
    const auto r = run(base + c.args);
    INFO(c.args << ": " << r.out);
    CHECK(r.status == 2);
    CHECK(r.out.find(c.message) != std::string::npos);
  }
  const auto r = run(kLxguard + " render --pcap /nonexistent.pcap --frame 1 --out /tmp");
  CHECK(r.status == 2);
  CHECK(r.out.find("/nonexistent.pcap") != std::string::npos);
}
