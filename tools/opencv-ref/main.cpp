// opencv-ref: holds lxguard's image kernels against real OpenCV (host only, needs libopencv-dev).
//
//   opencv-ref golden DIR          write the golden files (tests/data/golden/*.gold)
//   opencv-ref verify [CASES]      random images, every kernel: lxguard vs OpenCV, and the
//                                  contour-area closed form vs contourArea; exit 1 on a mismatch
//   opencv-ref bench [FRAMES]      the detection chain at 160 x 160: lxguard vs OpenCV, same run
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "lxguard/image/ccl.h"
#include "lxguard/image/detect.h"
#include "lxguard/image/dilate.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "lxguard/image/raster.h"
#include "tools/opencv-ref/ocv.h"
#include "tools/kernel-bench/scene.h"

using namespace lxg;
using namespace lxg::ref;
using golden::Case;
using golden::Kind;

namespace {

// ---- image generators ---------------------------------------------------------------------
cv::Mat random_u8(std::mt19937& rng, int w, int h) {
  cv::Mat m(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng() & 255);
  return m;
}

cv::Mat random_binary(std::mt19937& rng, int w, int h, double density) {
  std::bernoulli_distribution on(density);
  cv::Mat m(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = on(rng) ? 255 : 0;
  return m;
}

// Crosses of `colour` at random pixels, saturating, as the raster draws them; `edge` puts the
// centres on the border rows and columns.
cv::Mat crosses(std::mt19937& rng, int w, int h, int n, int colour, bool edge) {
  cv::Mat hits(h, w, CV_32S, cv::Scalar(0));
  for (int i = 0; i < n; ++i) {
    int c = static_cast<int>(rng() % static_cast<unsigned>(w)), r = static_cast<int>(rng() % static_cast<unsigned>(h));
    if (edge) {
      if (rng() & 1) c = (rng() & 1) ? 0 : w - 1;
      else r = (rng() & 1) ? 0 : h - 1;
    }
    const int dc[5] = {0, -1, 1, 0, 0}, dr[5] = {0, 0, 0, -1, 1};
    for (int k = 0; k < 5; ++k)
      if (c + dc[k] >= 0 && c + dc[k] < w && r + dr[k] >= 0 && r + dr[k] < h) hits.at<int>(r + dr[k], c + dc[k]) += 1;
  }
  cv::Mat out;
  hits.convertTo(out, CV_8U, colour);
  return out;
}

// Filled rectangles, ellipses, rings and 1-pixel lines, some crossing the border.
cv::Mat shapes(std::mt19937& rng, int w, int h, int n) {
  cv::Mat m(h, w, CV_8U, cv::Scalar(0));
  auto u = [&](int lo, int hi) { return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1)); };
  for (int i = 0; i < n; ++i) {
    const cv::Point a(u(-3, w + 2), u(-3, h + 2)), b(u(-3, w + 2), u(-3, h + 2));
    switch (rng() % 5) {
      case 0: cv::rectangle(m, a, b, cv::Scalar(255), cv::FILLED); break;
      case 1: cv::rectangle(m, a, b, cv::Scalar(255), 1); break;
      case 2: cv::line(m, a, b, cv::Scalar(255), 1, rng() & 1 ? cv::LINE_8 : cv::LINE_4); break;
      case 3: cv::circle(m, a, u(1, std::max(2, w / 4)), cv::Scalar(0), cv::FILLED); break;
      default: cv::circle(m, a, u(1, std::max(2, w / 4)), cv::Scalar(255), u(1, 3)); break;
    }
  }
  return m;
}

// Concentric square rings with blobs inside: most components are nested and must not appear.
cv::Mat nested_rings(int w, int h) {
  cv::Mat m(h, w, CV_8U, cv::Scalar(0));
  for (int k = 1; 4 * k < std::min(w, h) / 2; ++k)
    cv::rectangle(m, cv::Point(4 * k, 4 * k), cv::Point(w - 1 - 4 * k, h - 1 - 4 * k), cv::Scalar(255), 1);
  cv::circle(m, cv::Point(w / 2, h / 2), 1, cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Point(0, 0), cv::Point(2, 2), cv::Scalar(255), cv::FILLED);  // border blob
  m.at<std::uint8_t>(h - 1, w - 1) = 255;
  return m;
}

// Rings (some open, some nested) with specks inside: exercises components in holes.
cv::Mat rings_with_content(std::mt19937& rng, int w, int h) {
  cv::Mat m = shapes(rng, w, h, 2);
  auto u = [&](int hi) { return static_cast<int>(rng() % static_cast<unsigned>(hi + 1)); };
  for (int k = 0; k < 1 + u(4); ++k) {
    const cv::Point c(u(w - 1), u(h - 1));
    const int r = 1 + u(std::max(1, std::min(w, h) / 2));
    if (rng() & 1) cv::circle(m, c, r, cv::Scalar(255), 1 + u(1), rng() & 1 ? cv::LINE_8 : cv::LINE_4);
    else cv::rectangle(m, c - cv::Point(r, r), c + cv::Point(r, r), cv::Scalar(255), 1);
  }
  std::bernoulli_distribution speck(0.03);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (speck(rng)) m.at<std::uint8_t>(y, x) = 255;
  return m;
}

std::vector<golden::Point2> to_xz(const std::vector<Point>& pts) {
  std::vector<golden::Point2> o;
  for (const auto& p : pts) o.push_back({p.x_mm, p.z_mm});
  return o;
}

std::vector<golden::Comp> to_golden(const ComponentList& l) {
  std::vector<golden::Comp> o;
  for (const auto& c : l) o.push_back({c.x, c.y, c.w, c.h, c.pixels, c.area_x2});
  return o;
}

cv::Mat raster_mat(const std::vector<golden::Point2>& pts, const RasterParams& p) { return ref_raster(pts, p); }

// ---- golden ---------------------------------------------------------------------------------
Case image_case(Kind kind, const std::string& name, std::vector<std::int32_t> params,
                std::vector<cv::Mat> images) {
  Case c;
  c.kind = kind;
  c.name = name;
  c.params = std::move(params);
  for (const auto& m : images) c.images.push_back(lxg::ref::to_golden(m));
  return c;
}

bool write_file(const std::string& path, const std::vector<Case>& cases) {
  const auto bytes = golden::encode(cases);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
    std::fprintf(stderr, "opencv-ref: cannot write %s\n", path.c_str());
    if (f) std::fclose(f);
    return false;
  }
  std::fclose(f);
  std::printf("%s: %zu cases, %zu bytes\n", path.c_str(), cases.size(), bytes.size());
  return true;
}

const int kOddSizes[][2] = {{1, 1}, {1, 7}, {7, 1}, {2, 3}, {3, 2}, {5, 5}, {6, 13}, {11, 11},
                            {12, 10}, {33, 17}, {1, 256}, {256, 1}, {157, 161}};

std::vector<Case> gaussian_cases(std::mt19937& rng) {
  std::vector<Case> v;
  for (const auto& s : kOddSizes) {
    cv::Mat m = random_u8(rng, s[0], s[1]);
    v.push_back(image_case(Kind::kGaussian, "random " + std::to_string(s[0]) + "x" + std::to_string(s[1]), {}, {m, ocv_gaussian(m)}));
  }
  cv::Mat big = random_u8(rng, 256, 256);
  v.push_back(image_case(Kind::kGaussian, "random 256x256", {}, {big, ocv_gaussian(big)}));
  for (int n : {30, 300}) {
    cv::Mat m = crosses(rng, 160, 160, n, 34, false);
    v.push_back(image_case(Kind::kGaussian, "crosses " + std::to_string(n) + " colour 34 160x160", {}, {m, ocv_gaussian(m)}));
  }
  cv::Mat e = crosses(rng, 160, 160, 120, 34, true);
  v.push_back(image_case(Kind::kGaussian, "border crosses 160x160", {}, {e, ocv_gaussian(e)}));
  cv::Mat sat = crosses(rng, 64, 48, 400, 34, false);
  v.push_back(image_case(Kind::kGaussian, "saturated crosses 64x48", {}, {sat, ocv_gaussian(sat)}));
  for (const auto& s : {std::pair{9, 4}, std::pair{1, 5}, std::pair{5, 1}, std::pair{2, 2}}) {
    cv::Mat m = crosses(rng, s.first, s.second, 2, 34, true);
    v.push_back(image_case(Kind::kGaussian, "crosses " + std::to_string(s.first) + "x" + std::to_string(s.second), {}, {m, ocv_gaussian(m)}));
  }
  cv::Mat zero(50, 40, CV_8U, cv::Scalar(0)), full(40, 50, CV_8U, cv::Scalar(255));
  v.push_back(image_case(Kind::kGaussian, "all zero", {}, {zero, ocv_gaussian(zero)}));
  v.push_back(image_case(Kind::kGaussian, "all 255", {}, {full, ocv_gaussian(full)}));
  return v;
}

std::vector<Case> absdiff_cases(std::mt19937& rng) {
  std::vector<Case> v;
  for (const auto& s : {std::pair{61, 47}, std::pair{1, 1}, std::pair{3, 1}}) {
    cv::Mat a = random_u8(rng, s.first, s.second), b = random_u8(rng, s.first, s.second), o;
    cv::absdiff(a, b, o);
    v.push_back(image_case(Kind::kAbsdiff, "random " + std::to_string(s.first) + "x" + std::to_string(s.second), {}, {a, b, o}));
  }
  cv::Mat a = ocv_gaussian(crosses(rng, 160, 160, 300, 34, false));
  cv::Mat b = ocv_gaussian(crosses(rng, 160, 160, 200, 34, false)), o;
  cv::absdiff(a, b, o);
  v.push_back(image_case(Kind::kAbsdiff, "smoothed crosses 160x160", {}, {a, b, o}));
  return v;
}

std::vector<Case> threshold_cases(std::mt19937& rng) {
  std::vector<Case> v;
  cv::Mat m = random_u8(rng, 64, 48);
  for (int t : {0, 1, 9, 127, 128, 254, 255})
    v.push_back(image_case(Kind::kThreshold, "random 64x48 t " + std::to_string(t), {t}, {m, ocv_threshold(m, t)}));
  cv::Mat one(1, 1, CV_8U, cv::Scalar(10));
  for (int t : {9, 10})
    v.push_back(image_case(Kind::kThreshold, "1x1 value 10 t " + std::to_string(t), {t}, {one, ocv_threshold(one, t)}));
  cv::Mat d;
  cv::absdiff(ocv_gaussian(crosses(rng, 160, 160, 300, 34, false)), ocv_gaussian(crosses(rng, 160, 160, 200, 34, false)), d);
  v.push_back(image_case(Kind::kThreshold, "difference 160x160 t 9", {9}, {d, ocv_threshold(d, 9)}));
  return v;
}

std::vector<Case> dilate_cases(std::mt19937& rng) {
  std::vector<Case> v;
  cv::Mat sparse = random_binary(rng, 97, 83, 0.004);
  cv::Mat grey = random_u8(rng, 41, 37);
  for (int n = 0; n <= 15; ++n) {
    v.push_back(image_case(Kind::kDilate, "sparse binary 97x83 n " + std::to_string(n), {n}, {sparse, ocv_dilate(sparse, n)}));
    v.push_back(image_case(Kind::kDilate, "random 8-bit 41x37 n " + std::to_string(n), {n}, {grey, ocv_dilate(grey, n)}));
  }
  cv::Mat mask = ocv_threshold(ocv_gaussian(crosses(rng, 160, 160, 200, 34, false)), 9);
  for (int n : {1, 5, 13, 15})
    v.push_back(image_case(Kind::kDilate, "threshold mask 160x160 n " + std::to_string(n), {n}, {mask, ocv_dilate(mask, n)}));
  for (const auto& s : kOddSizes) {
    cv::Mat m = random_u8(rng, s[0], s[1]);
    for (int n : {1, 2, 20})
      v.push_back(image_case(Kind::kDilate, "random " + std::to_string(s[0]) + "x" + std::to_string(s[1]) + " n " + std::to_string(n), {n}, {m, ocv_dilate(m, n)}));
  }
  cv::Mat edge = crosses(rng, 50, 30, 10, 255, true);
  v.push_back(image_case(Kind::kDilate, "border crosses 50x30 n 7", {7}, {edge, ocv_dilate(edge, 7)}));
  return v;
}

Case contour_case(const std::string& name, const cv::Mat& m) {
  Case c = image_case(Kind::kContours, name, {}, {m});
  c.comps = ocv_contours(m);
  return c;
}

std::vector<Case> contour_cases(std::mt19937& rng) {
  std::vector<Case> v;
  for (double d : {0.05, 0.2, 0.4, 0.5, 0.6, 0.8})
    v.push_back(contour_case("random binary 64x64 density " + std::to_string(d), random_binary(rng, 64, 64, d)));
  v.push_back(contour_case("random binary 256x256 density 0.45", random_binary(rng, 256, 256, 0.45)));
  for (int i = 0; i < 6; ++i) v.push_back(contour_case("shapes 120x90 #" + std::to_string(i), shapes(rng, 120, 90, 12)));
  v.push_back(contour_case("shapes 256x256", shapes(rng, 256, 256, 40)));
  v.push_back(contour_case("nested rings 64x64", nested_rings(64, 64)));
  v.push_back(contour_case("nested rings 157x161", nested_rings(157, 161)));
  cv::Mat checker(20, 21, CV_8U);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 21; ++x) checker.at<std::uint8_t>(y, x) = (x + y) % 2 ? 255 : 0;
  v.push_back(contour_case("checkerboard 21x20", checker));
  cv::Mat lines(30, 30, CV_8U, cv::Scalar(0));
  cv::line(lines, {2, 2}, {27, 2}, cv::Scalar(255));
  cv::line(lines, {2, 5}, {2, 27}, cv::Scalar(255));
  cv::line(lines, {5, 5}, {27, 27}, cv::Scalar(255), 1, cv::LINE_8);
  cv::line(lines, {27, 5}, {8, 24}, cv::Scalar(255), 1, cv::LINE_4);
  v.push_back(contour_case("one-pixel lines 30x30", lines));
  for (const auto& s : kOddSizes) {
    v.push_back(contour_case("random " + std::to_string(s[0]) + "x" + std::to_string(s[1]), random_binary(rng, s[0], s[1], 0.5)));
  }
  v.push_back(contour_case("empty 16x9", cv::Mat(9, 16, CV_8U, cv::Scalar(0))));
  v.push_back(contour_case("full 16x9", cv::Mat(9, 16, CV_8U, cv::Scalar(255))));
  v.push_back(contour_case("grey values 40x30", crosses(rng, 40, 30, 40, 34, false)));
  cv::Mat many = random_binary(rng, 200, 200, 0.08);  // ~1500 isolated pixels: overflow
  v.push_back(contour_case("many components 200x200", many));
  for (int i = 0; i < 3; ++i) {
    cv::Mat m = ocv_dilate(ocv_threshold(ocv_gaussian(crosses(rng, 160, 160, 60, 34, i == 2)), 9), 4 + 3 * i);
    v.push_back(contour_case("dilated mask 160x160 #" + std::to_string(i), m));
  }
  return v;
}

Case raster_case(const std::string& name, const std::vector<golden::Point2>& pts, const RasterParams& p) {
  Case c = image_case(Kind::kRaster, name,
                      {p.x_min_mm, p.x_max_mm, p.z_min_mm, p.z_max_mm, p.width, p.height, p.colour},
                      {raster_mat(pts, p)});
  c.points = pts;
  return c;
}

std::vector<Case> raster_cases(std::mt19937& rng) {
  std::vector<Case> v;
  auto random_pts = [&](int n, const RasterParams& p, int margin) {
    std::uniform_int_distribution<int> ux(p.x_min_mm - margin, p.x_max_mm + margin),
        uz(p.z_min_mm - margin, p.z_max_mm + margin);
    std::vector<golden::Point2> pts;
    for (int i = 0; i < n; ++i) pts.push_back({ux(rng), uz(rng)});
    return pts;
  };
  RasterParams paper;
  v.push_back(raster_case("paper CR 160x160, 500 points", random_pts(500, paper, 300), paper));
  std::vector<golden::Point2> corners = {{-12500, 2300}, {12500, -1700}, {-12500, -1700}, {12500, 2300},
                                         {0, 300}, {0, 300}, {12501, 0}, {0, -1701}, {-12501, 2301}};
  v.push_back(raster_case("paper CR corners and outside", corners, paper));
  std::vector<golden::Point2> stack(12, golden::Point2{100, 100});
  v.push_back(raster_case("twelve points on one pixel (saturates)", stack, paper));
  for (const auto& s : {std::pair{157, 161}, std::pair{1, 1}, std::pair{2, 3}, std::pair{256, 256}, std::pair{1, 40}, std::pair{40, 1}}) {
    RasterParams p;
    p.width = s.first;
    p.height = s.second;
    p.colour = 34;
    v.push_back(raster_case("size " + std::to_string(s.first) + "x" + std::to_string(s.second), random_pts(300, p, 100), p));
  }
  RasterParams odd{-3000, 4001, 100, 1333, 150, 190, 200};
  v.push_back(raster_case("odd CR 150x190 colour 200", random_pts(400, odd, 50), odd));
  std::mt19937 srng(7);
  const auto scene = to_xz(scan_scene(crossing_scene(srng, 2, 1), srng));
  v.push_back(raster_case("crossing scene", scene, paper));
  return v;
}

std::vector<Case> chain_cases() {
  std::vector<Case> v;
  std::mt19937 rng(2021);
  const RasterParams p;
  const auto bg_pts = to_xz(scan_scene(background_scene(), rng));
  const cv::Mat bg_s = ocv_gaussian(raster_mat(bg_pts, p));
  struct Frame {
    const char* name;
    int pedestrians, cars;
  } frames[] = {{"empty crossing", 0, 0}, {"one pedestrian", 1, 0}, {"two pedestrians and a car", 2, 1},
                {"four pedestrians and two cars", 4, 2}};
  for (const auto& f : frames) {
    const auto pts = to_xz(scan_scene(crossing_scene(rng, f.pedestrians, f.cars), rng));
    const cv::Mat raw = raster_mat(pts, p);
    // The paper's settings, and a small dilation that keeps objects apart.
    for (const auto& [t, n] : {std::pair{9, 13}, std::pair{7, 2}}) {
      cv::Mat diff;
      cv::absdiff(ocv_gaussian(raw), bg_s, diff);
      const cv::Mat bin = ocv_threshold(diff, t), dil = ocv_dilate(bin, n);
      Case c = image_case(Kind::kChain, std::string(f.name) + " t " + std::to_string(t) + " n " + std::to_string(n),
                          {p.x_min_mm, p.x_max_mm, p.z_min_mm, p.z_max_mm, p.width, p.height, p.colour, t, n,
                           static_cast<std::int32_t>(bg_pts.size())},
                          {bg_s, bin, dil});
      c.points = bg_pts;
      c.points.insert(c.points.end(), pts.begin(), pts.end());
      c.comps = ocv_contours(dil);
      v.push_back(c);
    }
  }
  return v;
}

int cmd_golden(const std::string& dir) {
  std::mt19937 rng(20240601);
  bool ok = write_file(dir + "/gaussian.gold", gaussian_cases(rng));
  ok &= write_file(dir + "/absdiff.gold", absdiff_cases(rng));
  ok &= write_file(dir + "/threshold.gold", threshold_cases(rng));
  ok &= write_file(dir + "/dilate.gold", dilate_cases(rng));
  ok &= write_file(dir + "/contours.gold", contour_cases(rng));
  ok &= write_file(dir + "/raster.gold", raster_cases(rng));
  ok &= write_file(dir + "/chain.gold", chain_cases());
  return ok ? 0 : 1;
}

// ---- verify ---------------------------------------------------------------------------------
struct Tally {
  int cases = 0, failures = 0;
  void check(bool ok, const char* what, int w, int h, const std::string& extra = "") {
    ++cases;
    if (!ok && failures++ < 20) std::printf("MISMATCH %s %dx%d %s\n", what, w, h, extra.c_str());
  }
};

bool same(const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a != b) == 0; }

int cmd_verify(int n) {
  std::mt19937 rng(12345);
  static GaussianScratch gs;
  static DilateScratch ds;
  static BitDilateScratch bds;
  static CclScratch cs;
  static BitImage bits, bits_out;
  Tally g, d, db, c, area, fused;
  bool non_integral = false;
  for (int i = 0; i < n; ++i) {
    const int w = 1 + static_cast<int>(rng() % (i % 4 == 0 ? 256 : 40));
    const int h = 1 + static_cast<int>(rng() % (i % 4 == 1 ? 256 : 40));
    cv::Mat src;
    switch (rng() % 5) {
      case 0: src = random_u8(rng, w, h); break;
      case 4: src = rings_with_content(rng, w, h); break;
      case 1: src = crosses(rng, w, h, 1 + static_cast<int>(rng() % 50), 34, rng() & 1); break;
      case 2: src = random_binary(rng, w, h, (rng() % 100) / 100.0); break;
      default: src = shapes(rng, w, h, 1 + static_cast<int>(rng() % 12)); break;
    }
    // Gaussian.
    cv::Mat out(h, w, CV_8U);
    (void)gaussian11(cview(src), view(out), &gs);
    g.check(same(out, ocv_gaussian(src)), "gaussian", w, h);
    // Fused Gaussian + absdiff + threshold against the OpenCV sequence.
    {
      const cv::Mat bg_s = ocv_gaussian(crosses(rng, w, h, 1 + static_cast<int>(rng() % 30), 34, false));
      const int t = static_cast<int>(rng() % 40);
      cv::Mat diff;
      cv::absdiff(ocv_gaussian(src), bg_s, diff);
      const cv::Mat want = ocv_threshold(diff, t);
      cv::Mat got(h, w, CV_8U);
      (void)gaussian_absdiff_threshold(cview(src), cview(bg_s), static_cast<std::uint8_t>(t), view(got), &gs);
      static BitImage above;
      (void)threshold_bits(cview(bg_s), static_cast<std::uint8_t>(t), &above);
      (void)gaussian_absdiff_threshold_bits(cview(src), cview(bg_s), above, static_cast<std::uint8_t>(t), &bits_out, &gs);
      cv::Mat got_bits(h, w, CV_8U);
      (void)unpack_bits(bits_out, view(got_bits));
      fused.check(same(got, want) && same(got_bits, want), "fused gaussian-absdiff-threshold", w, h);
    }
    // Dilation, 8-bit and binary.
    const int dn = static_cast<int>(rng() % 22);
    (void)dilate(cview(src), view(out), static_cast<unsigned>(dn), &ds);
    d.check(same(out, ocv_dilate(src, dn)), "dilate", w, h, "n " + std::to_string(dn));
    (void)pack_bits(cview(src), &bits);
    (void)dilate_bits(bits, &bits_out, static_cast<unsigned>(dn), &bds);
    (void)unpack_bits(bits_out, view(out));
    db.check(same(out, ocv_dilate(src != 0, dn)), "dilate_bits", w, h, "n " + std::to_string(dn));
    // Contours: lxguard's components, and the closed form on its own.
    const auto want = ocv_contours(src, &non_integral);
    ComponentList got;
    const Status st = find_external_components(cview(src), &cs, &got);
    // Past the capacity the first kMaxComponents in raster order are kept: OpenCV's last ones.
    const bool ok = want.size() > kMaxComponents
                        ? st.code() == StatusCode::kResourceExhausted &&
                              to_golden(got) == std::vector<golden::Comp>(want.end() - kMaxComponents, want.end())
                        : (st.is_ok() && to_golden(got) == want);
    c.check(ok, "contours", w, h, std::to_string(want.size()) + " contours");
    const auto closed = closed_form_area_x2(src);
    bool area_ok = closed.size() == want.size();
    for (std::size_t k = 0; area_ok && k < closed.size(); ++k) area_ok = closed[k] == want[k].area_x2;
    area.check(area_ok, "closed-form area", w, h);
  }
  std::printf("gaussian %d/%d, fused %d/%d, dilate %d/%d, dilate_bits %d/%d, contours %d/%d, "
              "closed-form area %d/%d agree; contourArea x 2 %s integral\n",
              g.cases - g.failures, g.cases, fused.cases - fused.failures, fused.cases,
              d.cases - d.failures, d.cases, db.cases - db.failures, db.cases, c.cases - c.failures,
              c.cases, area.cases - area.failures, area.cases, non_integral ? "NOT always" : "always");
  // One test per property checked (each over all the random images), for the suite runner.
  const Tally* all[] = {&g, &fused, &d, &db, &c, &area};
  int failed = non_integral ? 1 : 0, failures = 0;
  for (const Tally* t : all) {
    failed += t->failures > 0;
    failures += t->failures;
  }
  std::printf("%d passed, %d failed\n", 6 - (failed - (non_integral ? 1 : 0)), failed);
  return failures == 0 && !non_integral ? 0 : 1;
}

// ---- bench ----------------------------------------------------------------------------------
double now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// CPU time of this thread: on a shared machine it leaves out the time spent descheduled.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) / 1e3;
}

int cmd_bench(int nframes) {
  std::mt19937 rng(99);
  const RasterMap map;  // the paper's CR, 160 x 160
  const DetectParams params;
  const auto bg_pts = scan_scene(background_scene(), rng);
  std::vector<std::vector<Point>> frames;
  std::size_t total_points = 0;
  for (int i = 0; i < nframes; ++i) {
    frames.push_back(scan_scene(crossing_scene(rng, i % 3, i % 4 == 3 ? 1 : 0), rng));
    total_points += frames.back().size();
  }
  static std::uint8_t raw[160 * 160];
  const ImageView raw_view{raw, 160, 160, 160};
  static GaussianScratch gs;
  static Background bg;
  static DetectScratch scratch;
  (void)raster_points(Span<const Point>(bg_pts.data(), bg_pts.size()), map, 34, raw_view);
  (void)background_from_raw(raw_view, &bg, &gs);
  cv::Mat bg_s(160, 160, CV_8U, bg.smoothed);

  // Results must agree before timing means anything.
  int mismatched = 0;
  std::size_t comps = 0;
  for (const auto& f : frames) {
    (void)raster_points(Span<const Point>(f.data(), f.size()), map, 34, raw_view);
    cv::Mat m(160, 160, CV_8U, raw), diff;
    cv::absdiff(ocv_gaussian(m), bg_s, diff);
    const auto want = ocv_contours(ocv_dilate(ocv_threshold(diff, params.threshold), params.dilate_iterations));
    ComponentList got;
    (void)detect_components(cview(m), &bg, params, &scratch, &got);
    mismatched += to_golden(got) != want;
    comps += got.size();
  }

  auto run_ours = [&](double (*clock)()) {
    const double t0 = clock();
    for (const auto& f : frames) {
      (void)raster_points(Span<const Point>(f.data(), f.size()), map, 34, raw_view);
      ComponentList got;
      (void)detect_components(ConstImageView(raw_view), &bg, params, &scratch, &got);
    }
    return (clock() - t0) / static_cast<double>(frames.size());
  };
  // The paper's chain: the same raster, then the OpenCV calls (background smoothed once).
  cv::Mat sm, diff, bin, dil;
  std::vector<std::vector<cv::Point>> contours;
  auto run_opencv = [&](double (*clock)()) {
    const double t0 = clock();
    for (const auto& f : frames) {
      (void)raster_points(Span<const Point>(f.data(), f.size()), map, 34, raw_view);
      cv::Mat m(160, 160, CV_8U, raw);
      cv::GaussianBlur(m, sm, cv::Size(11, 11), 0);
      cv::absdiff(sm, bg_s, diff);
      cv::threshold(diff, bin, params.threshold, 255, cv::THRESH_BINARY);
      cv::dilate(bin, dil, cv::Mat(), cv::Point(-1, -1), params.dilate_iterations);
      cv::findContours(dil, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      double sink = 0;
      for (const auto& c : contours) sink += cv::contourArea(c) + cv::boundingRect(c).width;
      if (sink < 0) std::puts("");
    }
    return (clock() - t0) / static_cast<double>(frames.size());
  };
  // Alternate the contenders and keep each one's best pass: on a shared machine both then see
  // the same conditions, and the best pass is the one least disturbed.
  // (The thread count is set once per phase: changing it rebuilds OpenCV's thread pool.)
  // With one OpenCV thread, everything runs on this thread, so thread CPU time compares too.
  const int threads = cv::getNumThreads();
  double ours = 1e30, ocv_default = 1e30, ocv_single = 1e30, ours_cpu = 1e30, ocv_cpu = 1e30;
  for (int phase = 0; phase < 2; ++phase) {
    cv::setNumThreads(phase == 0 ? threads : 1);
    double& ocv = phase == 0 ? ocv_default : ocv_single;
    for (int r = 0; r < 25; ++r) {
      ours = std::min(ours, run_ours(now_us));
      ocv = std::min(ocv, run_opencv(now_us));
      if (phase == 1) {
        ours_cpu = std::min(ours_cpu, run_ours(thread_cpu_us));
        ocv_cpu = std::min(ocv_cpu, run_opencv(thread_cpu_us));
      }
    }
  }
  std::printf("frames %zu, mean CR points %.0f, mean components %.2f, result mismatches %d\n",
              frames.size(), static_cast<double>(total_points) / static_cast<double>(frames.size()),
              static_cast<double>(comps) / static_cast<double>(frames.size()), mismatched);
  std::printf("lxguard chain (raster + detect_components): %8.2f us/frame\n", ours);
  std::printf("OpenCV chain, %d threads:                    %8.2f us/frame (%.1fx)\n", threads,
              ocv_default, ocv_default / ours);
  std::printf("OpenCV chain, 1 thread:                      %8.2f us/frame (%.1fx)\n", ocv_single,
              ocv_single / ours);
  std::printf("thread CPU time, lxguard vs OpenCV 1 thread:   %8.2f vs %.2f us/frame (%.1fx)\n", ours_cpu,
              ocv_cpu, ocv_cpu / ours_cpu);
  return mismatched == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "golden" && argc == 3) return cmd_golden(argv[2]);
  if (cmd == "verify") return cmd_verify(argc > 2 ? std::atoi(argv[2]) : 2000);
  if (cmd == "bench") return cmd_bench(argc > 2 ? std::atoi(argv[2]) : 60);
  std::fprintf(stderr,
               "usage: opencv-ref golden DIR | verify [CASES] | bench [FRAMES]\n"
               "  golden: write the golden files for the unit tests into DIR\n"
               "  verify: lxguard's kernels against OpenCV on random images\n"
               "  bench:  the 160x160 detection chain, lxguard vs OpenCV\n");
  return 2;
}
