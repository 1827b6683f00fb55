// The OpenCV 4 chain the paper ran, on the same raw images as lxguard's detect chain, in the same
// process: GaussianBlur(11x11, 0) -> absdiff(smoothed background) -> threshold(BINARY) ->
// dilate(Mat(), n) -> findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) -> contourArea and
// boundingRect of each contour. Output images are allocated once, outside the timed loop.
//
// Built with OpenCV only where `pkg-config --exists opencv4` (tools/bench-src/bench.mk defines
// LXG_BENCH_OPENCV); otherwise bench_opencv() reports available = false with the reason, and
// the bench prints "n/a" rows.
#pragma once

#include <string>

#include "tools/bench-src/workload.h"

namespace lxg::bench {

// One comparison: the OpenCV calls and lxguard's stage on the same inputs, timed interleaved
// (harness.h time_interleaved); median ns per frame.
struct OcvPair {
  double opencv_ns = 0;
  double lxguard_ns = 0;
};

struct OcvFigures {
  bool available = false;
  std::string note;     // why not available, or facts of the build (SIMD, parallel framework)
  std::string version;  // CV_VERSION
  int threads = 0;      // cv::getNumThreads() by default (the multi-threaded run)
  // The whole chain against lxguard's detect_components (the fused chain the pipeline runs):
  // OpenCV single-threaded (cv::setNumThreads(1)) and with its default thread count.
  OcvPair chain_1t;
  OcvPair chain_mt;
  // The kernels one by one, single-threaded, on the inputs lxguard's kernel stages get.
  OcvPair gaussian;        // GaussianBlur                                vs gaussian11
  OcvPair diff_threshold;  // absdiff + threshold                         vs absdiff_threshold
  OcvPair dilate;          // dilate of the 0/255 threshold image         vs dilate_bits
  OcvPair label;           // findContours + contourArea + boundingRect   vs find_external_components
  // Every frame's contours (box and 2 x area, in order) equal lxguard's components.
  bool agree = false;
  std::string mismatch;  // the first frame that differs, when !agree
};

// Runs lxguard's stages through `work` too (hence not const).
OcvFigures bench_opencv(Workload& work, double min_seconds);

}  // namespace lxg::bench
