// The paper's stage images of one frame (Figs. 4 and 5), computed from a Pipeline that has just
// reported that frame: the XZ projection (and, with a range gate, every CR point before it), the
// smoothed frame, the background, the difference, the threshold and dilated masks (the
// pipeline's own), and an RGB overview with the kept boxes and their track IDs, rejected
// components and labelled targets. `lxguard render` writes them as PNG files; `lxguard view`
// serves them beside the cloud. One place, so both always show the same images.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "tools/lib/labels.h"
#include "tools/lib/render.h"

namespace lxg::tools {

struct StageOptions {
  int scale = 4;       // nearest-neighbour upscaling, 1..16
  int diff_gain = 8;   // the difference image is multiplied by this, saturating
  const std::vector<LabelFrame>* labels = nullptr;  // targets to draw on the overview (may be null)
};

struct StageImage {
  std::string name;  // file stem: "1-projection", ..., "7-overview"
  std::string what;  // one line saying what it shows
  int width = 0, height = 0;
  std::vector<std::uint8_t> grey;  // upscaled, one channel (empty for the overview)
  RgbImage rgb;                    // the overview only
  bool is_rgb() const { return grey.empty(); }
};

struct StageSet {
  std::vector<StageImage> images;  // in the order above; the overview last
  std::size_t components = 0;      // external components of the dilated mask
  std::size_t rejected = 0;        // of those, the ones no kept object comes from
  std::size_t labelled = 0;        // labelled targets drawn
};

// Computes the images of report `r`, which `p` must have just returned (its images are the last
// frame's); `cr_points` are that frame's CR points before any range gate (for "0-all-points").
// The frame must have a model (state not calibrating). False with *error on failure.
bool compute_stage_images(const Pipeline& p, const FrameReport& r, Span<const Point> cr_points,
                          const StageOptions& options, StageSet* out, std::string* error);

// One image as PNG bytes (for serving) or as a file.
std::vector<std::uint8_t> stage_png(const StageImage& img);
bool write_stage_png(const std::string& path, const StageImage& img, std::string* error);

}  // namespace lxg::tools
