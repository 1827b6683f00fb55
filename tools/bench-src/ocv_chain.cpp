#include "tools/bench-src/ocv_chain.h"

#if LXG_BENCH_OPENCV

#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tools/bench-src/harness.h"

namespace lxg::bench {
namespace {

struct Chain {
  cv::Mat background;  // smoothed, as lxguard keeps it
  int threshold = 0;
  int iterations = 0;
  cv::Mat smooth, diff, bin, dilated;
  std::vector<std::vector<cv::Point>> contours;

  // Runs the chain on one raw image; returns the sum of areas and box corners (kept alive).
  double run(const cv::Mat& raw) {
    cv::GaussianBlur(raw, smooth, cv::Size(11, 11), 0);
    cv::absdiff(smooth, background, diff);
    cv::threshold(diff, bin, threshold, 255, cv::THRESH_BINARY);
    cv::dilate(bin, dilated, cv::Mat(), cv::Point(-1, -1), iterations);
    cv::findContours(dilated, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    double acc = 0;
    for (const auto& c : contours) {
      const cv::Rect r = cv::boundingRect(c);
      acc += cv::contourArea(c) + r.x + r.y + r.width + r.height;
    }
    return acc;
  }
};

cv::Mat as_mat(const std::vector<std::uint8_t>& pixels, int w, int h) {
  return cv::Mat(h, w, CV_8U, const_cast<std::uint8_t*>(pixels.data()));
}

cv::Mat unpack(const BitImage& b) {
  cv::Mat m(b.height, b.width, CV_8U);
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) m.at<std::uint8_t>(y, x) = b.get(static_cast<std::size_t>(x), static_cast<std::size_t>(y)) ? 255 : 0;
  return m;
}

// "parallel framework: pthreads" from the build information (there is no public getter).
std::string parallel_framework() {
  const std::string info = cv::getBuildInformation();
  const auto at = info.find("Parallel framework:");
  if (at == std::string::npos) return "parallel framework: ?";
  const auto end = info.find('\n', at);
  std::string v = info.substr(at + 19, end - at - 19);
  v.erase(0, v.find_first_not_of(' '));
  return "parallel framework: " + v;
}

}  // namespace

OcvFigures bench_opencv(Workload& work, double min_seconds) {
  OcvFigures o;
  o.available = true;
  o.version = CV_VERSION;
  const int w = work.settings().map.width, h = work.settings().map.height;
  const auto& frames = work.frame_data();
  const std::size_t n = frames.size();
  std::vector<cv::Mat> raws, smoothed, binaries, dilated;
  for (const FrameData& f : frames) {
    raws.push_back(as_mat(f.raw, w, h));
    smoothed.push_back(as_mat(f.smoothed, w, h));
    binaries.push_back(unpack(f.binary));
    dilated.push_back(unpack(f.dilated));
  }
  Chain chain;
  const Background& bg = work.background();
  chain.background = cv::Mat(h, w, CV_8U, const_cast<std::uint8_t*>(bg.smoothed)).clone();
  chain.threshold = work.settings().detect.threshold;
  chain.iterations = work.settings().detect.dilate_iterations;

  // The results must agree before the timing means anything.
  o.agree = true;
  for (std::size_t i = 0; i < n && o.agree; ++i) {
    chain.run(raws[i]);
    const ComponentList& want = frames[i].components;
    bool same = chain.contours.size() == want.size();
    for (std::size_t k = 0; same && k < want.size(); ++k) {
      const cv::Rect r = cv::boundingRect(chain.contours[k]);
      const double a2 = 2.0 * cv::contourArea(chain.contours[k]);
      same = r.x == want[k].x && r.y == want[k].y && r.width == want[k].w && r.height == want[k].h &&
             std::llround(a2) == want[k].area_x2;
    }
    if (!same) {
      o.agree = false;
      o.mismatch = "frame " + std::to_string(i) + ": " + std::to_string(chain.contours.size()) +
                   " contours vs " + std::to_string(want.size()) + " components";
    }
  }

  o.threads = cv::getNumThreads();
  const auto pair = [&](Stage ours, const std::function<void()>& theirs) {
    std::uint64_t sink = 0;
    const auto t = time_interleaved({theirs, [&] { sink += work.run(ours); }}, n, 2, 15, min_seconds);
    keep(sink);
    return OcvPair{t[0].median_ns, t[1].median_ns};
  };
  const auto whole_chain = [&] {
    double acc = 0;
    for (const cv::Mat& r : raws) acc += chain.run(r);
    keep(acc);
  };
  cv::setNumThreads(1);
  o.chain_1t = pair(Stage::kDetect, whole_chain);
  o.gaussian = pair(Stage::kGaussian, [&] {
    for (const cv::Mat& r : raws) cv::GaussianBlur(r, chain.smooth, cv::Size(11, 11), 0);
    keep(chain.smooth.data[0]);
  });
  o.diff_threshold = pair(Stage::kDiffThreshold, [&] {
    for (const cv::Mat& sm : smoothed) {
      cv::absdiff(sm, chain.background, chain.diff);
      cv::threshold(chain.diff, chain.bin, chain.threshold, 255, cv::THRESH_BINARY);
    }
    keep(chain.bin.data[0]);
  });
  o.dilate = pair(Stage::kDilate, [&] {
    for (const cv::Mat& b : binaries) cv::dilate(b, chain.dilated, cv::Mat(), cv::Point(-1, -1), chain.iterations);
    keep(chain.dilated.data[0]);
  });
  o.label = pair(Stage::kLabel, [&] {
    double acc = 0;
    for (const cv::Mat& d : dilated) {
      cv::findContours(d, chain.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      for (const auto& c : chain.contours) acc += cv::contourArea(c) + cv::boundingRect(c).area();
    }
    keep(acc);
  });
  cv::setNumThreads(o.threads);
  o.chain_mt = pair(Stage::kDetect, whole_chain);
  o.note = parallel_framework() + (cv::checkHardwareSupport(CV_CPU_AVX2) ? "; AVX2 dispatch" : "") +
           (cv::useOptimized() ? "" : "; optimisations off");
  return o;
}

}  // namespace lxg::bench

#else  // no OpenCV in this build

namespace lxg::bench {

OcvFigures bench_opencv(Workload&, double) {
  OcvFigures o;
  o.note = "n/a (libopencv-dev not installed)";
  return o;
}

}  // namespace lxg::bench

#endif
