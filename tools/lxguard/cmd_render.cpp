// lxguard render: PNG images of each stage of one frame, like the paper's Figs. 4 and 5:
// projection, smoothed, background, difference, threshold, dilated, and an overview with the
// kept boxes and their track IDs (and the labelled targets, given --labels).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tools/lib/args.h"
#include "tools/lib/labels.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/stage_images.h"
#include "tools/lib/run_setup.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

int fail(const std::string& why, int code = 2) {
  std::fflush(stdout);
  std::fprintf(stderr, "lxguard render: %s\n", why.c_str());
  return code;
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
  p.set_cr_points_observer([](void* c, Span<const Point> pts, bool frame_start) {
    auto& v = *static_cast<std::vector<Point>*>(c);
    if (frame_start) v.clear();
    v.insert(v.end(), pts.begin(), pts.end());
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

  tools::StageOptions options;
  options.scale = scale;
  options.diff_gain = static_cast<int>(*gain);
  options.labels = &labels;
  tools::StageSet stages;
  if (!tools::compute_stage_images(p, *r, Span<const Point>(cr_now.data(), cr_now.size()), options, &stages, &error))
    return fail(error, 1);

  const std::string dir = args->get("out");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail(dir + ": " + ec.message(), 1);
  const std::string stem = dir + "/frame" + std::to_string(*frame) + "-";
  const RasterMap& m = p.settings().map;
  std::printf("lxguard render: frame %llu (t_us %u, state %s): %zu objects kept of %zu components "
              "(%zu rejected: under min_area %u and not backed by the points), %zu labelled targets; "
              "images %d x %d (x%d):\n",
              static_cast<unsigned long long>(*frame), r->t_us, node_state_name(r->state), r->objects.size(),
              stages.components, stages.rejected, p.settings().objects.min_area, stages.labelled,
              m.width * scale, m.height * scale, scale);
  for (const tools::StageImage& img : stages.images) {
    const std::string path = stem + img.name + ".png";
    if (!tools::write_stage_png(path, img, &error)) return fail(error, 1);
    std::printf("  %s  %s\n", path.c_str(), img.what.c_str());
  }
  return 0;
}

}  // namespace lxg::cli
