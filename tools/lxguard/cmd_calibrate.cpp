// lxguard calibrate: the background model of a site from sweeps of its empty scene
// (calibrate.h), written as a calibration file (calib_file.h) for `lxguard run --background`.
// The node runs the same Calibrator through the same Pipeline on its CALIBRATE command.
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lxguard/site/calib_file.h"
#include "lxguard/app/pipeline.h"
#include "tools/lib/args.h"
#include "tools/lib/cr_suggest.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/run_setup.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

// Command-line overrides of the config's background section (RunSetup takes a plain function).
struct Overrides {
  BackgroundMode mode = BackgroundMode::kLearned;
  std::int64_t frames = -1;  // -1: the config's
  std::int64_t skip = -1;
} g_over;

void apply_overrides(Config* c) {
  c->background.mode = g_over.mode;
  if (g_over.frames > 0) c->background.calibration_frames = static_cast<std::uint16_t>(g_over.frames);
  if (g_over.skip >= 0) c->background.frame = static_cast<std::uint32_t>(g_over.skip);
}

std::string excess_text(int e) { return e == INT16_MIN ? "n/a" : (e > 0 ? "+" : "") + std::to_string(e); }

// The range gate's phase (range_gate.h): what it learned, and per later (band) sweep the points
// it gated; null when the gate is off.
struct GateSummary {
  const RangeGateReport* report = nullptr;  // set on the frame that completed the gate
  std::vector<std::pair<std::uint32_t, std::uint32_t>> gated;  // (frame, gated points) of band sweeps
  std::uint32_t gated_of(std::uint32_t frame) const {
    for (const auto& [f, g] : gated)
      if (f == frame) return g;
    return 0;
  }
};

nlohmann::ordered_json gate_json(const GateSummary& g) {
  using ojson = nlohmann::ordered_json;
  const RangeGateReport& r = *g.report;
  ojson sweeps = ojson::array();
  for (int k = 0; k < r.sweeps; ++k)
    sweeps.push_back({{"sweep", k}, {"frame", r.sweep[k].frame}, {"points", r.sweep[k].points},
                      {"cells", r.sweep[k].cells}});
  return {{"margin_mm", r.margin_mm}, {"min_sweeps", r.min_sweeps}, {"bin_cdeg", kRangeGateBinCdeg},
          {"cells", kRangeGateCells}, {"seen_cells", r.seen_cells}, {"static_cells", r.static_cells},
          {"unsupported_cells", r.unsupported_cells}, {"filled_cells", r.filled_cells},
          {"nearest_static_mm", r.nearest_static_mm},
          {"sweeps", sweeps}};
}

void print_gate(const GateSummary& g, std::FILE* out) {
  const RangeGateReport& r = *g.report;
  std::fprintf(out, "range gate from %u sweep%s (margin %u mm, a static range needs %u sweeps): %u of %zu cells "
               "(16 lasers x %.1f deg) hold a static range, %u more saw returns no %u sweeps agreed on; "
               "%u of those took a steady neighbour's (weak cells); nearest static range %.2f m\n",
               r.sweeps, r.sweeps == 1 ? "" : "s", r.margin_mm, r.min_sweeps, r.static_cells, kRangeGateCells,
               kRangeGateBinCdeg / 100.0, r.unsupported_cells, r.min_sweeps, r.filled_cells,
               r.nearest_static_mm / 1000.0);
  std::fprintf(out, "  sweep  frame  points  cells\n");
  for (int k = 0; k < r.sweeps; ++k)
    std::fprintf(out, "  %-5d  %-5u  %-6u  %u\n", k, r.sweep[k].frame, r.sweep[k].points, r.sweep[k].cells);
}

nlohmann::ordered_json report_json(const CalibrationReport& r, const Config& c, const GateSummary& g) {
  using ojson = nlohmann::ordered_json;
  ojson sweeps = ojson::array();
  for (int k = 0; k < r.sweeps; ++k) {
    const SweepCheck& s = r.sweep[k];
    ojson j = {{"sweep", k}, {"frame", s.frame}, {"t_us", s.t_us}, {"points", s.points},
               {"returns", s.returns}, {"coverage_pct", s.coverage_pct}, {"changed_px", s.changed_px}};
    if (g.report) j["gated"] = g.gated_of(s.frame);
    if (r.leave_one_out) {
      j["outside_px"] = s.outside_px;
      j["max_excess"] = s.max_excess;
      j["largest_area_x2"] = s.largest_area_x2;
      j["detections"] = s.detections;
    }
    sweeps.push_back(j);
  }
  ojson out = {{"mode", background_mode_name(r.mode)},
               {"threshold", c.detect.threshold},
               {"tolerance_px", ojson::array({c.background.tolerance_px[0], c.background.tolerance_px[1]})},
               {"spread_gain_pct", c.background.spread_gain_pct},
               {"sweeps", sweeps},
               {"issue", calibration_issue_name(r.issue)}};
  if (g.report) out["range_gate"] = gate_json(g);
  if (r.failed_sweep >= 0) out["failed_sweep"] = r.failed_sweep;
  if (r.issue == CalibrationIssue::kNone) {
    out["learned"] = {{"lit_px", r.lit_px}, {"tolerant_px", r.tolerant_px},
                      {"max_tolerance_up", r.max_tolerance_up}, {"max_tolerance_down", r.max_tolerance_down},
                      {"mean_band", r.mean_band_x16 / 16.0}, {"paper_band", 2 * c.detect.threshold + 1}};
    out["margin"] = {{"leave_one_out", r.leave_one_out},
                     {"worst_excess", r.leave_one_out ? ojson(r.worst_excess) : ojson(nullptr)},
                     {"worst_area_x2", r.worst_area_x2},
                     {"limit_area_x2", r.limit_area_x2},
                     {"in_sample_excess", r.in_sample_excess}};
  }
  return out;
}

void print_text(const CalibrationReport& r, const Config& c, const GateSummary& g, std::FILE* out) {
  if (g.report) print_gate(g, out);
  std::fprintf(out, "%s background from %u%s sweep%s at threshold %u (tolerance_px [%u, %u], spread_gain_pct %u)\n",
               background_mode_name(r.mode), r.sweeps, g.report ? " gated" : "", r.sweeps == 1 ? "" : "s",
               c.detect.threshold, c.background.tolerance_px[0], c.background.tolerance_px[1],
               c.background.spread_gain_pct);
  std::fprintf(out, "  sweep  frame  t_us        points  %sreturns  cover  changed  %s\n", g.report ? "gated   " : "",
               r.leave_one_out ? "leave-one-out: outside_px  max_excess  largest_area/limit  detections" : "");
  for (int k = 0; k < r.sweeps; ++k) {
    const SweepCheck& s = r.sweep[k];
    std::fprintf(out, "  %-5d  %-5u  %-10u  %-6u  ", k, s.frame, s.t_us, s.points);
    if (g.report) std::fprintf(out, "%-6u  ", g.gated_of(s.frame));
    std::fprintf(out, "%-7u  %3u%%  %7u", s.returns, s.coverage_pct, s.changed_px);
    if (r.leave_one_out)
      std::fprintf(out, "   %10u  %10s  %8.1f/%-8.1f  %u", s.outside_px, excess_text(s.max_excess).c_str(),
                   s.largest_area_x2 / 2.0, r.limit_area_x2 / 2.0, s.detections);
    std::fprintf(out, "%s\n", k == r.failed_sweep ? "   <- refused" : "");
  }
  if (r.issue != CalibrationIssue::kNone) return;
  std::fprintf(out, "learned: %u lit pixels, %u with a tolerance (up to +%u / -%u levels); mean band %.1f levels "
               "wide where lit (the paper's: %u)\n",
               r.lit_px, r.tolerant_px, r.max_tolerance_up, r.max_tolerance_down, r.mean_band_x16 / 16.0,
               2 * c.detect.threshold + 1);
  if (r.leave_one_out)
    std::fprintf(out, "margin: each sweep against the model of the others: worst pixel %s levels %s the band, "
                 "largest component %.1f of the %.1f an object needs: no sweep raises a detection\n",
                 std::to_string(std::abs(r.worst_excess)).c_str(), r.worst_excess > 0 ? "outside" : "inside",
                 r.worst_area_x2 / 2.0, r.limit_area_x2 / 2.0);
  else
    std::fprintf(out, "margin: no leave-one-out check with fewer than 3 sweeps\n");
  std::fprintf(out, "in-sample: every sweep lies %d or more levels inside its band\n", -r.in_sample_excess);
}

int fail(const std::string& why, int code = 2) {
  std::fprintf(stderr, "lxguard calibrate: %s\n", why.c_str());
  return code;
}

}  // namespace

int cmd_calibrate(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F --out B [options] | --pcap F --suggest-cr [options]",
      "Learns the site's background model from sweeps of the empty scene and writes it as a\n"
      "calibration file for `lxguard run --background B` (calib_file.h documents the format).\n"
      "Learned mode: N consecutive fully seen sweeps from frame K; the golden background is\n"
      "their median, and each pixel gets a tolerance from what the sweeps showed (the sensor's\n"
      "scatter at this site). The calibration checks itself: each sweep is run through the\n"
      "detection chain against the model of the others, and a sweep that is not fully seen,\n"
      "has far fewer returns, holds something the others do not, or a scene that keeps moving,\n"
      "is refused, naming the sweep (exit 1). Golden mode: the paper's one frame, no tolerance.\n"
      "With background.range_gate (default on, learned mode) the first N sweeps learn a per-ray\n"
      "range gate (range_gate.h: a point counts only when clearly in front of the static surface\n"
      "its ray saw) and the next N sweeps, gated, learn the model above: 2N sweeps in all.\n"
      "Prints what was learned and the margin: how far the sweeps stayed below detection.",
      {{"pcap", "F", "a pcap/pcapng capture of the empty scene (or raw payloads with --raw)"},
       {"raw", nullptr, "F is raw 1206-byte payloads back to back (vlp16-go recording.bin)"},
       {"config", "C", "JSON config (its background section: calibration_frames, tolerance_px, ...)"},
       {"frames", "N", "sweeps to learn from, 1..16 (default background.calibration_frames)"},
       {"skip", "K", "first frame to use, counted from 0 (default background.frame)"},
       {"mode", "M", "learned (default) or golden (the paper's single frame)"},
       {"out", "B", "write the calibration file here"},
       {"suggest-cr", nullptr, "also propose the CR floor (cr_mm.z min) that leaves the ground out"},
       {"json", nullptr, "print the report as one JSON object on stdout"}},
      &code);
  if (!args) return code;
  if (!args->positional().empty()) return fail("unexpected argument '" + args->positional()[0] + "'");
  if (!args->has("pcap")) return fail("--pcap F is required (see --help)");
  if (!args->has("out") && !args->has("suggest-cr")) return fail("give --out B, --suggest-cr or both");
  std::string error;
  auto frames = args->get_int("frames", -1, 1, kMaxCalibrationFrames, &error);
  auto skip = args->get_int("skip", -1, 0, kMaxBackgroundFrame, &error);
  if (!frames || !skip) return fail(error);
  g_over = Overrides{};
  g_over.frames = *frames;
  g_over.skip = *skip;
  if (args->has("mode") && !parse_background_mode(args->get("mode").c_str(), &g_over.mode))
    return fail("--mode: expected learned or golden");

  const tools::ReplayedCapture replayed{args->get("pcap"), args->has("raw") ? kVlp16PacketBytes : 0,
                                        "lxguard calibrate"};
  auto setup = tools::RunSetup::create(args->get("config"), "", &error, apply_overrides, &replayed);
  if (!setup) return fail(error);
  const Config& cfg = setup->config();
  Pipeline& pipeline = setup->pipeline();
  // Every CR point of each frame (the Pipeline filters a gated frame's in place).
  std::vector<Point> cr_now;
  pipeline.set_cr_points_observer([](void* c, Span<const Point> pts, bool frame_start) {
    auto& v = *static_cast<std::vector<Point>*>(c);
    if (frame_start) v.clear();
    v.insert(v.end(), pts.begin(), pts.end());
  }, &cr_now);
  const std::string pcap = args->get("pcap");
  tools::CaptureFile file;
  if (!file.open(pcap, &error, args->has("raw") ? kVlp16PacketBytes : 0)) return fail(error);

  const std::uint32_t first = cfg.background.frame;
  const int needed = calibration_sweeps(calibration_params(cfg)) * (range_gate_active(cfg) ? 2 : 1);
  std::vector<Point> cr_points;
  int sweeps_seen = 0;
  const FrameReport* done = nullptr;
  std::string refusal;
  GateSummary gate;
  RangeGateReport gate_report;  // (a copy: the pipeline's is reused by a restart)
  auto handle = [&](const FrameReport* r) {
    if (!r || done || !refusal.empty() || r->frame < first) return;
    if (r->range_gate_learned) {
      gate_report = *r->range_gate_learned;
      gate.report = &gate_report;
      gate.gated.clear();
    }
    if (r->range_gate) gate.gated.emplace_back(r->frame, r->gated_points);
    if (r->calibration == nullptr && r->state == NodeState::kFault) {
      refusal = "frame " + std::to_string(r->frame) + " (sweep " + std::to_string(sweeps_seen) +
                "): not fully seen (" + r->fault_reason + "): calibration needs " + std::to_string(needed) +
                " consecutive full sweeps";
      return;
    }
    for (const Point& p : cr_now) cr_points.push_back(p);
    ++sweeps_seen;
    if (r->calibration) done = r;
  };
  UdpDatagram d;
  while (!done && refusal.empty() && file.next_datagram(pipeline.settings().net, &d))
    handle(pipeline.on_datagram(d.kind, d.payload));
  if (!done && refusal.empty()) handle(pipeline.flush());
  if (!file.end_error().empty()) return fail(file.end_error(), 1);
  const Status model = pipeline.sweep().model_status();
  if (!model.is_ok()) return fail(pcap + ": " + model.reason());
  if (!refusal.empty()) return fail(pcap + ": " + refusal, 1);
  if (!done) {
    const NetCounters& net = file.net_counters();
    std::string why = pcap + ": only " + std::to_string(sweeps_seen) + " full sweeps from frame " +
                      std::to_string(first) + ", need " + std::to_string(needed);
    if (net.data_datagrams == 0 && net.dropped[NetDrop::kWrongSource] > 0)
      why += " (no data from lidar.source_ip: set it, or 0.0.0.0 for any source)";
    return fail(why, 1);
  }

  const CalibrationReport& rep = *done->calibration;
  const bool json = args->has("json");
  nlohmann::ordered_json j = report_json(rep, cfg, gate);
  j["pcap"] = pcap;
  if (!json) {
    std::printf("lxguard calibrate: %s: ", pcap.c_str());
    print_text(rep, cfg, gate, stdout);
  }
  if (args->has("suggest-cr")) {
    const tools::CrFloorSuggestion s = tools::suggest_cr_floor(cr_points, sweeps_seen, cfg.cr);
    if (json)
      j["suggest_cr"] = {{"ground_found", s.ground_found},
                         {"z", nlohmann::ordered_json::array({s.floor_mm, cfg.cr.z.max_mm})},
                         {"ground_mm", nlohmann::ordered_json::array({s.ground_bottom_mm, s.ground_top_mm})},
                         {"returns_per_sweep", s.returns_per_sweep},
                         {"removed_per_sweep", s.removed_per_sweep},
                         {"remaining_per_sweep", s.remaining_per_sweep}};
    else
      std::printf("%s\n", tools::describe(s, cfg.cr).c_str());
  }
  if (rep.issue != CalibrationIssue::kNone) {
    const SweepCheck& s = rep.sweep[rep.failed_sweep];
    if (json) std::printf("%s\n", j.dump().c_str());
    return fail(pcap + ": sweep " + std::to_string(rep.failed_sweep) + " (frame " + std::to_string(s.frame) +
                    ", t_us " + std::to_string(s.t_us) + "): " + done->fault_reason,
                1);
  }
  if (args->has("out")) {
    CalibrationFileInfo info;
    info.geometry = calibration_geometry(cfg);
    info.mode = rep.mode;
    info.sweeps = rep.sweeps;
    info.tolerance_x_px = cfg.background.tolerance_px[0];
    info.tolerance_z_px = cfg.background.tolerance_px[1];
    info.spread_gain_pct = cfg.background.spread_gain_pct;
    info.threshold = cfg.detect.threshold;
    info.first_frame = rep.sweep[0].frame;
    info.first_t_us = rep.sweep[0].t_us;
    info.worst_excess = rep.leave_one_out ? rep.worst_excess : INT16_MIN;
    const RangeGate& rg = pipeline.range_gate();
    if (gate.report) {
      info.range_min_sweeps = gate.report->min_sweeps;
      info.range_gate_sweeps = gate.report->sweeps;
    }
    const Background& bg = pipeline.background();
    std::vector<std::uint8_t> bytes(calibration_file_bytes(bg.width, bg.height, rg.valid()));
    auto n = encode_calibration_file(bg, info, MutableByteSpan(bytes.data(), bytes.size()), &rg);
    if (!n.is_ok()) return fail(std::string("calibration file: ") + n.status().reason(), 1);
    const std::string out = args->get("out");
    std::ofstream f(out, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(*n));
    if (!f.good()) return fail(out + ": cannot write");
    if (json) j["out"] = out;
    else std::printf("wrote %s (%zu bytes)\n", out.c_str(), *n);
  }
  if (json) std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace lxg::cli
