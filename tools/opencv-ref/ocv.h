// OpenCV side of the reference tool: the calls lxguard replaces, and independent references
// (raster, the contour-area closed form) written with OpenCV primitives.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "lxguard/image/image.h"
#include "tests/golden.h"

namespace lxg::ref {

struct RasterParams {
  int x_min_mm = -12500, x_max_mm = 12500, z_min_mm = -1700, z_max_mm = 2300;
  int width = 160, height = 160, colour = 34;
};

inline ConstImageView cview(const cv::Mat& m) {
  return ConstImageView(m.data, static_cast<std::uint16_t>(m.cols), static_cast<std::uint16_t>(m.rows),
                        m.step);
}
inline ImageView view(cv::Mat& m) {
  return ImageView{m.data, static_cast<std::uint16_t>(m.cols), static_cast<std::uint16_t>(m.rows), m.step};
}
inline golden::Image to_golden(const cv::Mat& m) {
  golden::Image g;
  g.width = m.cols;
  g.height = m.rows;
  for (int y = 0; y < m.rows; ++y) g.pixels.insert(g.pixels.end(), m.ptr(y), m.ptr(y) + m.cols);
  return g;
}

inline cv::Mat ocv_gaussian(const cv::Mat& m) {
  cv::Mat o;
  cv::GaussianBlur(m, o, cv::Size(11, 11), 0);
  return o;
}
inline cv::Mat ocv_dilate(const cv::Mat& m, int n) {
  cv::Mat o;
  cv::dilate(m, o, cv::Mat(), cv::Point(-1, -1), n);
  return o;
}
inline cv::Mat ocv_threshold(const cv::Mat& m, int t) {
  cv::Mat o;
  cv::threshold(m, o, t, 255, cv::THRESH_BINARY);
  return o;
}

// findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) + boundingRect + 2 x contourArea, in
// OpenCV's order; pixels from connectedComponentsWithStats (8-connected) at the contour's first
// point. Sets *non_integral when some 2 x area is not an integer (never expected).
std::vector<golden::Comp> ocv_contours(const cv::Mat& bin, bool* non_integral = nullptr);

// The closed form of REFERENCE.md section 3, computed independently for each contour: the
// component with its holes filled (flood fill of its complement from outside, 4-connected),
// 2 x 2 windows with 4 pixels count 2, with 3 count 1. Same order as ocv_contours.
std::vector<std::uint32_t> closed_form_area_x2(const cv::Mat& bin);

// Reference raster: floor mapping in double precision, each pixel min(255, hits x colour).
cv::Mat ref_raster(const std::vector<golden::Point2>& pts, const RasterParams& p);

}  // namespace lxg::ref
