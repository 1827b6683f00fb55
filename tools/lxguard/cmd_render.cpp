// lxguard render: PNG images of each stage of one frame, like the paper's Figs. 4 and 5:
// projection, smoothed, background, difference, threshold, dilated, and an overview with the
// kept boxes and their track IDs (and the labelled targets, given --labels).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lxguard/image/ccl.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "lxguard/scene/objects.h"
#include "lxguard/image/raster.h"
#include "tools/lib/args.h"
#include "tools/lib/evaluation.h"
#include "tools/lib/labels.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/render.h"
#include "tools/lib/run_setup.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

constexpr tools::Rgb kKept = {40, 255, 40};
constexpr tools::Rgb kRejected = {220, 40, 40};
constexpr tools::Rgb kLabel = {255, 210, 0};

int fail(const std::string& why, int code = 2) {
  std::fflush(stdout);
  std::fprintf(stderr, "lxguard render: %s\n", why.c_str());
  return code;
}

// An image of the frame's size in host memory.
struct Plane {
  std::vector<std::uint8_t> px;
  ImageView view;
  Plane(std::uint16_t w, std::uint16_t h) : px(std::size_t{w} * h, 0), view{px.data(), w, h, w} {}
};

// The pixel box a label's mm box covers (clipped to the CR), or false when it misses the image.
bool label_pixels(const RasterMap& m, const tools::BoxXZ& b, int* x, int* y, int* w, int* h) {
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

}  // namespace

int cmd_render(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F --frame N --out DIR [--config C] [--background B] [--labels L] [--scale K]",
      "Runs the pipeline up to frame N and writes PNG images of its stages (the paper's Figs. 4\n"
      "and 5): the XZ projection, the smoothed frame, the smoothed golden background, the\n"
      "difference, the threshold mask, the dilated mask, and an overview with the kept boxes and\n"
      "their track IDs (green), rejected components (red: under the min area and not backed by\n"
      "the points) and, with --labels, the labelled targets (yellow). Images are upscaled by\n"
      "nearest neighbour. Prints the files.",
      {{"pcap", "F", "the capture"},
       {"frame", "N", "the frame to draw (counted from 0, as lxguard run numbers them)"},
       {"out", "DIR", "output directory (made if missing)"},
       {"config", "C", "JSON config (defaults: the paper's values)"},
       {"background", "B", "golden background or calibration file (default: from the input)"},
       {"labels", "L", "labels (JSON Lines) whose targets to draw on the overview"},
       {"scale", "K", "upscaling factor 1..16 (default 4)"},
       {"diff-gain", "G", "the difference image is multiplied by G, saturating (1..255, default 8)"}},
      &code);
  if (!args) return code;
  std::string error;
  if (!args->has("pcap") || !args->has("frame") || !args->has("out"))
    return fail("--pcap F, --frame N and --out DIR are required");
  const auto frame = args->get_int("frame", 0, 0, UINT32_MAX, &error);
  const auto scale_opt = args->get_int("scale", 4, 1, 16, &error);
  const auto gain = args->get_int("diff-gain", 8, 1, 255, &error);
  if (!frame || !scale_opt || !gain) return fail(error);
  const int scale = static_cast<int>(*scale_opt);
  std::vector<tools::LabelFrame> labels;
  if (args->has("labels") && !tools::read_labels(args->get("labels"), &labels, &error)) return fail(error);
  const tools::ReplayedCapture replayed{args->get("pcap"), 0, "lxguard render"};
  auto setup = tools::RunSetup::create(args->get("config"), args->get("background"), &error, nullptr, &replayed);
  if (!setup) return fail(error);
  Pipeline& p = setup->pipeline();
  // Every CR point of each frame (the Pipeline filters a gated frame's in place).
  std::vector<Point> cr_now;
  p.set_cr_points_observer([](void* c, Span<const Point> pts) {
    static_cast<std::vector<Point>*>(c)->assign(pts.begin(), pts.end());
  }, &cr_now);
  tools::CaptureFile file;
  if (!file.open(args->get("pcap"), &error)) return fail(error);

  const FrameReport* r = nullptr;
  const auto want = static_cast<std::uint64_t>(*frame);
  std::uint64_t frames = 0;
  UdpDatagram d;
  while (!r && file.next_datagram(p.settings().net, &d))
    if (const FrameReport* f = p.on_datagram(d.kind, d.payload); f && frames++ == want) r = f;
  if (!r && file.end_error().empty())
    if (const FrameReport* f = p.flush(); f && frames++ == want) r = f;
  if (!file.end_error().empty()) return fail(file.end_error(), 1);
  if (!r)
    return fail(args->get("pcap") + ": no frame " + std::to_string(*frame) + " (the capture has " +
                std::to_string(frames) + " frames)");
  if (r->state == NodeState::kCalibrating)
    return fail("frame " + std::to_string(*frame) + " is still calibrating (the golden background is frame " +
                std::to_string(setup->config().background.frame) +
                " or the first full frame after it): pick a later frame or give --background");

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
  if (!st.is_ok() || (!cs.is_ok() && cs.code() != StatusCode::kResourceExhausted)) return fail(cs.reason(), 1);
  for (std::size_t i = 0; i < diff.px.size(); ++i)
    shown_diff.px[i] = static_cast<std::uint8_t>(std::min<std::int64_t>(255, diff.px[i] * *gain));

  // The overview: the projection, the dilated mask tinted blue, then the boxes.
  tools::RgbImage overview = tools::upscale_grey(raw, scale);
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
  std::size_t rejected = 0;
  for (std::size_t i = 0; i < components.size(); ++i) {
    bool kept = false;
    for (const Object& o : r->objects) kept = kept || o.component == i;
    if (kept) continue;
    const Component& c = components[i];
    tools::draw_box(&overview, c.x, c.y, c.w, c.h, scale, 1, kRejected);
    ++rejected;
  }
  std::size_t labelled = 0;
  if (!labels.empty()) {
    const std::vector<std::ptrdiff_t> lined = tools::line_up_frames(labels, {r->t_us});
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (lined[i] != 0) continue;
      for (const tools::LabelTarget& t : labels[i].targets) {
        int x, y, w, h;
        if (!label_pixels(m, tools::target_box(t), &x, &y, &w, &h)) continue;
        tools::draw_box(&overview, x, y, w, h, scale, std::max(1, scale / 4), kLabel);
        ++labelled;
      }
    }
  }
  const int font = std::max(1, (3 * scale + 2) / 4), thick = std::max(1, scale / 2);
  for (std::size_t i = 0; i < r->objects.size(); ++i) {
    const Object& o = r->objects[i];
    tools::draw_box(&overview, o.box_x, o.box_y, o.box_w, o.box_h, scale, thick, kKept);
    const std::uint32_t id = i < r->object_ids.size() ? r->object_ids[i] : 0;
    if (id == 0) continue;
    // The ID in the box's top-left corner, on a dark patch so that it reads on any background.
    const int tx = o.box_x * scale + thick + 1, ty = o.box_y * scale + thick + 1;
    for (int y = ty - 1; y < ty + tools::number_height(font) + 1; ++y)
      for (int x = tx - 1; x < tx + tools::number_width(id, font) + 1; ++x) overview.set(x, y, {0, 0, 0});
    tools::draw_number(&overview, tx, ty, id, font, kKept);
  }

  const std::string dir = args->get("out");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail(dir + ": " + ec.message(), 1);
  const std::string stem = dir + "/frame" + std::to_string(*frame) + "-";
  const int ow = m.width * scale, oh = m.height * scale;
  struct Out {
    std::string name;
    ConstImageView img;
    std::string what;
  };
  const std::string t = std::to_string(s.detect.threshold), n = std::to_string(s.detect.dilate_iterations);
  std::vector<Out> planes = {
      {"1-projection", raw,
       r->range_gate ? "XZ projection of the foreground CR points: " +
                           std::to_string(r->sweep.points - r->gated_points - r->isolated_points) + " of " +
                           std::to_string(r->sweep.points) + " (the range gate took out " +
                           std::to_string(r->gated_points) + " behind the static surface of their ray" +
                           (s.isolated.enabled ? ", " + std::to_string(r->isolated_points) + " isolated returns went)"
                                               : std::string(")"))
                     : std::string("XZ projection of the CR points (raw raster)")},
      {"2-smoothed", smoothed.view, "GaussianBlur 11x11 of the projection"},
      {"3-background", p.background().view(),
       p.background().learned ? "the learned reference (median of the calibration sweeps)"
       : r->background_mode == BackgroundMode::kLearned
           ? "the learned reference (median of the calibration sweeps; no pixel needed a tolerance)"
           : "the smoothed golden background"},
      {"4-difference", shown_diff.view, "|smoothed - background| x " + std::to_string(*gain)},
      {"5-threshold", binary.view,
       p.background().learned ? "outside the learned band: reference - " + t + " - tolerance .. reference + " + t +
                                    " + tolerance"
                              : "difference > " + t},
      {"6-dilated", dilated.view, "threshold mask dilated " + n + " times (3x3)"}};
  // With the range gate, also every CR point before it: the difference is what it took out.
  Plane all(m.width, m.height);
  if (r->range_gate) {
    if (!raster_points(Span<const Point>(cr_now.data(), cr_now.size()), m, s.point_colour, all.view).is_ok())
      return fail("raster: refused", 1);
    planes.insert(planes.begin(), {"0-all-points", all.view,
                                   "XZ projection of every CR point, before the range gate (" +
                                       std::to_string(r->sweep.points) + " points)"});
  }
  std::printf("lxguard render: frame %llu (t_us %u, state %s): %zu objects kept of %zu components "
              "(%zu rejected: under min_area %u and not backed by the points), %zu labelled targets; "
              "images %d x %d (x%d):\n",
              static_cast<unsigned long long>(*frame), r->t_us, node_state_name(r->state), r->objects.size(),
              components.size(), rejected, s.objects.min_area, labelled, ow, oh, scale);
  for (const Out& o : planes) {
    const std::string path = stem + o.name + ".png";
    if (!tools::write_png_grey(path, ow, oh, tools::upscale(o.img, scale), &error)) return fail(error, 1);
    std::printf("  %s  %s\n", path.c_str(), o.what.c_str());
  }
  const std::string path = stem + "7-overview.png";
  if (!tools::write_png_rgb(path, overview, &error)) return fail(error, 1);
  std::printf("  %s  projection, dilated mask (blue), kept boxes with track IDs (green), rejected "
              "components (red)%s\n",
              path.c_str(), labels.empty() ? "" : ", labelled targets (yellow)");
  return 0;
}

}  // namespace lxg::cli
