#include "tools/opencv-ref/ocv.h"

#include <cmath>

namespace lxg::ref {
namespace {

struct Found {
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat labels;  // 8-connected component labels (CV_32S)
  cv::Mat stats;
};

Found find(const cv::Mat& bin) {
  Found f;
  cv::findContours(bin, f.contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::Mat centroids;
  cv::connectedComponentsWithStats(bin != 0, f.labels, f.stats, centroids, 8, CV_32S);
  return f;
}

}  // namespace

std::vector<golden::Comp> ocv_contours(const cv::Mat& bin, bool* non_integral) {
  const Found f = find(bin);
  std::vector<golden::Comp> out;
  for (const auto& c : f.contours) {
    const cv::Rect r = cv::boundingRect(c);
    const double a2 = 2.0 * cv::contourArea(c);
    if (non_integral && a2 != std::floor(a2)) *non_integral = true;
    golden::Comp k;
    k.x = static_cast<std::uint16_t>(r.x);
    k.y = static_cast<std::uint16_t>(r.y);
    k.w = static_cast<std::uint16_t>(r.width);
    k.h = static_cast<std::uint16_t>(r.height);
    const int label = f.labels.at<int>(c[0]);
    k.pixels = static_cast<std::uint32_t>(f.stats.at<int>(label, cv::CC_STAT_AREA));
    k.area_x2 = static_cast<std::uint32_t>(std::llround(a2));
    out.push_back(k);
  }
  return out;
}

std::vector<std::uint32_t> closed_form_area_x2(const cv::Mat& bin) {
  const Found f = find(bin);
  std::vector<std::uint32_t> out;
  for (const auto& c : f.contours) {
    const int label = f.labels.at<int>(c[0]);
    // Complement of the component, padded by one pixel of "outside", flooded from the corner.
    cv::Mat notc(bin.rows + 2, bin.cols + 2, CV_8U, cv::Scalar(255));
    for (int y = 0; y < bin.rows; ++y)
      for (int x = 0; x < bin.cols; ++x)
        if (f.labels.at<int>(y, x) == label) notc.at<std::uint8_t>(y + 1, x + 1) = 0;
    cv::floodFill(notc, cv::Point(0, 0), cv::Scalar(128), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
    std::uint32_t area2 = 0;
    for (int y = 1; y < bin.rows; ++y)
      for (int x = 1; x < bin.cols; ++x) {
        int in = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) in += notc.at<std::uint8_t>(y + dy, x + dx) != 128;
        area2 += in == 4 ? 2u : in == 3 ? 1u : 0u;
      }
    out.push_back(area2);
  }
  return out;
}

cv::Mat ref_raster(const std::vector<golden::Point2>& pts, const RasterParams& p) {
  cv::Mat hits(p.height, p.width, CV_32S, cv::Scalar(0));
  const double sx = static_cast<double>(p.x_max_mm) - p.x_min_mm;
  const double sz = static_cast<double>(p.z_max_mm) - p.z_min_mm;
  for (const auto& q : pts) {
    if (q.x_mm < p.x_min_mm || q.x_mm > p.x_max_mm || q.z_mm < p.z_min_mm || q.z_mm > p.z_max_mm)
      continue;
    const int col = std::min(p.width - 1, static_cast<int>(std::floor((q.x_mm - p.x_min_mm) * p.width / sx)));
    const int row = std::min(p.height - 1, static_cast<int>(std::floor((p.z_max_mm - q.z_mm) * p.height / sz)));
    const int dc[5] = {0, -1, 1, 0, 0}, dr[5] = {0, 0, 0, -1, 1};
    for (int k = 0; k < 5; ++k) {
      const int c = col + dc[k], r = row + dr[k];
      if (c >= 0 && c < p.width && r >= 0 && r < p.height) hits.at<int>(r, c) += 1;
    }
  }
  cv::Mat out;
  hits.convertTo(out, CV_8U, p.colour);  // saturates at 255
  return out;
}

}  // namespace lxg::ref
