#include "lxguard/image/detect.h"

#include <cstring>

#include "lxguard/image/imageops.h"

namespace lxg {

namespace {

std::size_t plane_bytes(const Background& bg) {
  return static_cast<std::size_t>(bg.width) * bg.height;
}

// A model with no tolerance: the paper's golden background.
void clear_tolerance(Background* bg) {
  std::memset(bg->tolerance_up, 0, plane_bytes(*bg));
  std::memset(bg->tolerance_down, 0, plane_bytes(*bg));
  bg->learned = false;
  bg->above_threshold = -1;
}

}  // namespace

Status background_from_raw(ConstImageView raw, Background* bg, GaussianScratch* scratch) {
  LXG_TRY(check_view(raw, "background: bad raw image"));
  if (bg == nullptr) return Status(StatusCode::kInvalidArgument, "background: no output");
  bg->width = raw.width;
  bg->height = raw.height;
  clear_tolerance(bg);
  const Status st = gaussian11(raw, bg->mutable_plane(bg->smoothed), scratch);
  if (!st) bg->width = bg->height = 0;
  return st;
}

Status background_from_smoothed(ConstImageView smoothed, Background* bg) {
  LXG_TRY(check_view(smoothed, "background: bad smoothed image"));
  if (bg == nullptr) return Status(StatusCode::kInvalidArgument, "background: no output");
  bg->width = smoothed.width;
  bg->height = smoothed.height;
  clear_tolerance(bg);
  for (std::size_t y = 0; y < smoothed.height; ++y)
    std::memcpy(bg->smoothed + y * smoothed.width, smoothed.row(y), smoothed.width);
  return Status::ok();
}

void background_changed(Background* bg) {
  bg->above_threshold = -1;
  bg->learned = false;
  const std::size_t n = plane_bytes(*bg);
  for (std::size_t i = 0; i < n && !bg->learned; ++i)
    bg->learned = (bg->tolerance_up[i] | bg->tolerance_down[i]) != 0;
}

Status background_prepare(Background* bg, std::uint8_t t) {
  if (bg == nullptr || !bg->valid())
    return Status(StatusCode::kFailedPrecondition, "background: not set");
  if (bg->above_threshold == t) return Status::ok();
  const std::size_t n = plane_bytes(*bg);
  for (std::size_t i = 0; i < n; ++i) {
    const int b = bg->smoothed[i];
    const int lo = b - t - bg->tolerance_down[i], hi = b + t + bg->tolerance_up[i];
    bg->lower[i] = static_cast<std::uint8_t>(lo < 0 ? 0 : lo);
    bg->upper[i] = static_cast<std::uint8_t>(hi > 255 ? 255 : hi);
  }
  LXG_TRY(threshold_bits(bg->plane(bg->lower), 0, &bg->above));
  bg->above_threshold = t;
  return Status::ok();
}

Status detect_components(ConstImageView frame_raw, Background* bg, const DetectParams& params,
                         DetectScratch* scratch, ComponentList* out, DetectStats* stats) {
  if (scratch == nullptr || out == nullptr)
    return Status(StatusCode::kInvalidArgument, "detect: no scratch or output");
  LXG_TRY(check_view(frame_raw, "detect: bad frame image"));
  LXG_TRY(background_prepare(bg, params.threshold));
  if (frame_raw.width != bg->width || frame_raw.height != bg->height)
    return Status(StatusCode::kInvalidArgument, "detect: frame and background sizes differ");
  LXG_TRY(gaussian_band_bits(frame_raw, bg->plane(bg->lower), bg->plane(bg->upper), bg->above,
                             &scratch->binary, &scratch->gaussian));
  LXG_TRY(dilate_bits(scratch->binary, &scratch->dilated, params.dilate_iterations,
                      &scratch->dilate));
  DetectStats st;
  const Status result = find_external_components(scratch->dilated, &scratch->ccl, out, &st.ccl);
  if (stats) {
    const std::size_t nwords = bit_words_per_row(scratch->binary.width);
    for (std::size_t y = 0; y < scratch->binary.height; ++y)
      for (std::size_t w = 0; w < nwords; ++w)
        if (const std::uint32_t bits = scratch->binary.words[y][w]; bits != 0)  // most are (no popcount instruction)
          st.binary_pixels += static_cast<std::uint32_t>(__builtin_popcount(bits));
    *stats = st;
  }
  return result;
}

}  // namespace lxg
