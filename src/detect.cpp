#include "lxguard/detect.h"

#include <cstring>

#include "lxguard/imageops.h"

namespace lxg {

Status background_from_raw(ConstImageView raw, Background* bg, GaussianScratch* scratch) {
  LXG_TRY(check_view(raw, "background: bad raw image"));
  if (bg == nullptr) return Status(StatusCode::kInvalidArgument, "background: no output");
  bg->width = raw.width;
  bg->height = raw.height;
  bg->above_threshold = -1;
  const ImageView dst{bg->smoothed, raw.width, raw.height, raw.width};
  const Status st = gaussian11(raw, dst, scratch);
  if (!st) bg->width = bg->height = 0;
  return st;
}

Status background_from_smoothed(ConstImageView smoothed, Background* bg) {
  LXG_TRY(check_view(smoothed, "background: bad smoothed image"));
  if (bg == nullptr) return Status(StatusCode::kInvalidArgument, "background: no output");
  bg->width = smoothed.width;
  bg->height = smoothed.height;
  bg->above_threshold = -1;
  for (std::size_t y = 0; y < smoothed.height; ++y)
    std::memcpy(bg->smoothed + y * smoothed.width, smoothed.row(y), smoothed.width);
  return Status::ok();
}

Status background_prepare(Background* bg, std::uint8_t t) {
  if (bg == nullptr || !bg->valid())
    return Status(StatusCode::kFailedPrecondition, "background: not set");
  if (bg->above_threshold == t) return Status::ok();
  LXG_TRY(threshold_bits(bg->view(), t, &bg->above));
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
  LXG_TRY(gaussian_absdiff_threshold_bits(frame_raw, bg->view(), bg->above, params.threshold,
                                          &scratch->binary, &scratch->gaussian));
  LXG_TRY(dilate_bits(scratch->binary, &scratch->dilated, params.dilate_iterations,
                      &scratch->dilate));
  DetectStats st;
  const Status result = find_external_components(scratch->dilated, &scratch->ccl, out, &st.ccl);
  if (stats) {
    const std::size_t nwords = bit_words_per_row(scratch->binary.width);
    for (std::size_t y = 0; y < scratch->binary.height; ++y)
      for (std::size_t w = 0; w < nwords; ++w)
        st.binary_pixels += static_cast<std::uint32_t>(__builtin_popcount(scratch->binary.words[y][w]));
    *stats = st;
  }
  return result;
}

}  // namespace lxg
