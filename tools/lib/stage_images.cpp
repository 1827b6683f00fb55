#include "tools/lib/stage_images.h"

#include <algorithm>
#include <memory>

#include "lxguard/image/ccl.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "lxguard/image/raster.h"
#include "lxguard/scene/objects.h"
#include "tools/lib/evaluation.h"

namespace lxg::tools {
namespace {

constexpr Rgb kKept = {40, 255, 40};
constexpr Rgb kRejected = {220, 40, 40};
constexpr Rgb kLabel = {255, 210, 0};

// An image of the frame's size in host memory.
struct Plane {
  std::vector<std::uint8_t> px;
  ImageView view;
  Plane(std::uint16_t w, std::uint16_t h) : px(std::size_t{w} * h, 0), view{px.data(), w, h, w} {}
};

// The pixel box a label's mm box covers (clipped to the CR), or false when it misses the image.
bool label_pixels(const RasterMap& m, const BoxXZ& b, int* x, int* y, int* w, int* h) {
  auto clamp = [](std::int32_t v, std::int32_t lo, std::int32_t hi) { return v < lo ? lo : v > hi ? hi : v; };
  if (b.x_max < m.x_min_mm || b.x_min > m.x_max_mm || b.z_max < m.z_min_mm || b.z_min > m.z_max_mm) return false;
  Pixel top_left{}, bottom_right{};
  if (!map_point(m, clamp(b.x_min, m.x_min_mm, m.x_max_mm), clamp(b.z_max, m.z_min_mm, m.z_max_mm), &top_left) ||
      !map_point(m, clamp(b.x_max, m.x_min_mm, m.x_max_mm), clamp(b.z_min, m.z_min_mm, m.z_max_mm), &bottom_right))
    return false;
  *x = top_left.col;
  *y = top_left.row;
  *w = bottom_right.col - top_left.col + 1;
  *h = bottom_right.row - top_left.row + 1;
  return true;
}

StageImage grey_stage(const std::string& name, ConstImageView img, int scale, std::string what) {
  StageImage s;
  s.name = name;
  s.what = std::move(what);
  s.width = img.width * scale;
  s.height = img.height * scale;
  s.grey = upscale(img, scale);
  return s;
}

}  // namespace

bool compute_stage_images(const Pipeline& p, const FrameReport& r, Span<const Point> cr_points,
                          const StageOptions& options, StageSet* out, std::string* error) {
  const int scale = options.scale;
  const PipelineSettings& s = p.settings();
  const RasterMap& m = s.map;
  const ConstImageView raw = p.last_raw();
  Plane smoothed(m.width, m.height), diff(m.width, m.height), shown_diff(m.width, m.height),
      binary(m.width, m.height), dilated(m.width, m.height);
  auto scratch = std::make_unique<GaussianScratch>();
  Status st = gaussian11(raw, smoothed.view, scratch.get());
  if (st.is_ok()) st = absdiff(smoothed.view, p.background().view(), diff.view);
  // The masks are the pipeline's own (its fused kernel's output for this frame).
  if (st.is_ok()) st = unpack_bits(p.detect_scratch().binary, binary.view);
  if (st.is_ok()) st = unpack_bits(p.detect_scratch().dilated, dilated.view);
  auto ccl = std::make_unique<CclScratch>();
  ComponentList components;
  const Status cs = st.is_ok() ? find_external_components(p.detect_scratch().dilated, ccl.get(), &components)
                               : st;
  if (!st.is_ok() || (!cs.is_ok() && cs.code() != StatusCode::kResourceExhausted)) {
    *error = cs.reason();
    return false;
  }
  for (std::size_t i = 0; i < diff.px.size(); ++i)
    shown_diff.px[i] = static_cast<std::uint8_t>(std::min<std::int64_t>(255, diff.px[i] * options.diff_gain));

  // The overview: the projection, the dilated mask tinted blue, then the boxes.
  RgbImage overview = upscale_grey(raw, scale);
  for (int y = 0; y < overview.height; ++y)
    for (int x = 0; x < overview.width; ++x)
      if (dilated.view.at(static_cast<std::size_t>(x / scale), static_cast<std::size_t>(y / scale))) {
        std::uint8_t* px = overview.at(x, y);
        px[0] = static_cast<std::uint8_t>(px[0] * 3 / 5);
        px[1] = static_cast<std::uint8_t>(px[1] * 3 / 5);
        px[2] = static_cast<std::uint8_t>(std::min(255, px[2] * 3 / 5 + 110));
      }
  // Rejected: the components the frame's objects do not come from (under the min area, and not
  // kept by the small-object rule either).
  out->components = components.size();
  out->rejected = 0;
  for (std::size_t i = 0; i < components.size(); ++i) {
    bool kept = false;
    for (const Object& o : r.objects) kept = kept || o.component == i;
    if (kept) continue;
    const Component& c = components[i];
    draw_box(&overview, c.x, c.y, c.w, c.h, scale, 1, kRejected);
    ++out->rejected;
  }
  out->labelled = 0;
  if (options.labels && !options.labels->empty()) {
    const std::vector<LabelFrame>& labels = *options.labels;
    const std::vector<std::ptrdiff_t> lined = line_up_frames(labels, {r.t_us});
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (lined[i] != 0) continue;
      for (const LabelTarget& t : labels[i].targets) {
        int x, y, w, h;
        if (!label_pixels(m, target_box(t), &x, &y, &w, &h)) continue;
        draw_box(&overview, x, y, w, h, scale, std::max(1, scale / 4), kLabel);
        ++out->labelled;
      }
    }
  }
  const int font = std::max(1, (3 * scale + 2) / 4), thick = std::max(1, scale / 2);
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const Object& o = r.objects[i];
    draw_box(&overview, o.box_x, o.box_y, o.box_w, o.box_h, scale, thick, kKept);
    const std::uint32_t id = i < r.object_ids.size() ? r.object_ids[i] : 0;
    if (id == 0) continue;
    // The ID in the box's top-left corner, on a dark patch so that it reads on any background.
    const int tx = o.box_x * scale + thick + 1, ty = o.box_y * scale + thick + 1;
    for (int y = ty - 1; y < ty + number_height(font) + 1; ++y)
      for (int x = tx - 1; x < tx + number_width(id, font) + 1; ++x) overview.set(x, y, {0, 0, 0});
    draw_number(&overview, tx, ty, id, font, kKept);
  }

  const std::string t = std::to_string(s.detect.threshold), n = std::to_string(s.detect.dilate_iterations);
  out->images.clear();
  // With the range gate, also every CR point before it: the difference is what it took out.
  if (r.range_gate) {
    Plane all(m.width, m.height);
    if (!raster_points(cr_points, m, s.point_colour, all.view).is_ok()) {
      *error = "raster: refused";
      return false;
    }
    out->images.push_back(grey_stage("0-all-points", all.view, scale,
                                     "XZ projection of every CR point, before the range gate (" +
                                         std::to_string(r.sweep.points) + " points)"));
  }
  out->images.push_back(grey_stage(
      "1-projection", raw, scale,
      r.range_gate ? "XZ projection of the foreground CR points: " +
                         std::to_string(r.sweep.points - r.gated_points - r.isolated_points) + " of " +
                         std::to_string(r.sweep.points) + " (the range gate took out " +
                         std::to_string(r.gated_points) + " behind the static surface of their ray" +
                         (s.isolated.enabled ? ", " + std::to_string(r.isolated_points) + " isolated returns went)"
                                             : std::string(")"))
                   : std::string("XZ projection of the CR points (raw raster)")));
  out->images.push_back(grey_stage("2-smoothed", smoothed.view, scale, "GaussianBlur 11x11 of the projection"));
  out->images.push_back(grey_stage(
      "3-background", p.background().view(), scale,
      p.background().learned ? "the learned reference (median of the calibration sweeps)"
      : r.background_mode == BackgroundMode::kLearned
          ? "the learned reference (median of the calibration sweeps; no pixel needed a tolerance)"
          : "the smoothed golden background"));
  out->images.push_back(grey_stage("4-difference", shown_diff.view, scale,
                                   "|smoothed - background| x " + std::to_string(options.diff_gain)));
  out->images.push_back(grey_stage(
      "5-threshold", binary.view, scale,
      p.background().learned ? "outside the learned band: reference - " + t + " - tolerance .. reference + " + t +
                                   " + tolerance"
                             : "difference > " + t));
  out->images.push_back(grey_stage("6-dilated", dilated.view, scale, "threshold mask dilated " + n + " times (3x3)"));
  StageImage ov;
  ov.name = "7-overview";
  ov.what = std::string("projection, dilated mask (blue), kept boxes with track IDs (green), rejected "
                        "components (red)") +
            (options.labels && !options.labels->empty() ? ", labelled targets (yellow)" : "");
  ov.width = overview.width;
  ov.height = overview.height;
  ov.rgb = std::move(overview);
  out->images.push_back(std::move(ov));
  return true;
}

std::vector<std::uint8_t> stage_png(const StageImage& img) {
  return img.is_rgb() ? png_bytes(img.width, img.height, 3, img.rgb.pixels.data())
                      : png_bytes(img.width, img.height, 1, img.grey.data());
}

bool write_stage_png(const std::string& path, const StageImage& img, std::string* error) {
  return img.is_rgb() ? write_png_rgb(path, img.rgb, error) : write_png_grey(path, img.width, img.height, img.grey, error);
}

}  // namespace lxg::tools
