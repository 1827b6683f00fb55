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

struct OcvFigures {
  bool available = false;
  std::string note;     // why not available, or facts of the build (SIMD, parallel framework)
  std::string version;  // CV_VERSION
  int threads = 0;      // cv::getNumThreads() by default (the multi-threaded run)
  // Median ns per frame; the chain single-threaded (cv::setNumThreads(1)) and with the
  // default thread count.
  double chain_1t_ns = 0;
  double chain_mt_ns = 0;
  // The same kernels one by one, single-threaded, on the inputs lxguard's kernels get.
  double gaussian_ns = 0;        // GaussianBlur
  double diff_threshold_ns = 0;  // absdiff + threshold
  double dilate_ns = 0;          // dilate on the 0/255 threshold image
  double label_ns = 0;           // findContours + contourArea + boundingRect
  // Every frame's contours (box and 2 x area, in order) equal lxguard's components.
  bool agree = false;
  std::string mismatch;  // the first frame that differs, when !agree
};

OcvFigures bench_opencv(const Workload& work, double min_seconds);

}  // namespace lxg::bench
