// lxguard eval: the paper's metrics (REFERENCE.md section 5) of a pipeline run against labels.
#include <cstdio>
#include <string>
#include <vector>

#include "tools/lib/args.h"
#include "tools/lib/evaluation.h"
#include "tools/lib/latency.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/run_setup.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {

int cmd_eval(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F --labels L [--config C] [--background B] [--json]",
      "Runs the pipeline over a capture and scores every frame against its labels (lxguard sim\n"
      "writes both): TP/TN/FP/FN and sensitivity, specificity, precision, F1 as in the paper's\n"
      "Table 7, plus tracking figures (ID switches, speed error) and per-class recall.",
      {{"pcap", "F", "the capture"},
       {"labels", "L", "its labels (JSON Lines)"},
       {"config", "C", "JSON config (defaults: the paper's values)"},
       {"background", "B", "golden background or calibration file (default: from the input)"},
       {"json", nullptr, "print one JSON object instead of the table"}},
      &code);
  if (!args) return code;
  std::string error;
  if (!args->has("pcap") || !args->has("labels")) {
    std::fprintf(stderr, "lxguard eval: --pcap F and --labels L are required\n");
    return 2;
  }
  std::vector<tools::LabelFrame> labels;
  if (!tools::read_labels(args->get("labels"), &labels, &error)) {
    std::fprintf(stderr, "lxguard eval: %s\n", error.c_str());
    return 2;
  }
  const tools::ReplayedCapture replayed{args->get("pcap"), 0, "lxguard eval"};
  auto setup = tools::RunSetup::create(args->get("config"), args->get("background"), &error, nullptr, &replayed);
  if (!setup) {
    std::fprintf(stderr, "lxguard eval: %s\n", error.c_str());
    return 2;
  }
  Pipeline& p = setup->pipeline();
  tools::CaptureFile file;
  if (!file.open(args->get("pcap"), &error)) {
    std::fprintf(stderr, "lxguard eval: %s\n", error.c_str());
    return 2;
  }
  std::vector<tools::DetectionFrame> dets;
  UdpDatagram d;
  while (file.next_datagram(p.settings().net, &d))
    if (const FrameReport* r = p.on_datagram(d.kind, d.payload)) dets.push_back(tools::detection_frame(*r, p.settings().map));
  if (const FrameReport* r = p.flush()) dets.push_back(tools::detection_frame(*r, p.settings().map));
  if (!file.end_error().empty()) {
    std::fprintf(stderr, "lxguard eval: %s\n", file.end_error().c_str());
    return 1;
  }
  if (dets.empty()) {
    std::fprintf(stderr, "lxguard eval: %s: no frames (%s)\n", args->get("pcap").c_str(),
                 p.sweep().model_status().is_ok() ? "check lidar.source_ip and the ports" : p.sweep().model_status().reason());
    return 1;
  }
  const tools::Evaluation e = tools::evaluate(labels, dets);
  std::vector<tools::LateTarget> late;
  const tools::LatencyMap latency = tools::first_detection_latency(labels, dets, &late);
  if (args->has("json")) {
    std::string j = tools::evaluation_json(e);
    j.pop_back();  // (its closing brace: the latency joins the object)
    std::printf("%s,\"first_detection\":%s,\"first_detection_late\":%s}\n", j.c_str(), tools::latency_json(latency).c_str(),
                tools::late_targets_json(late).c_str());
  } else {
    std::fputs(tools::evaluation_table(e, "lxguard eval: " + args->get("pcap")).c_str(), stdout);
    std::fputs(tools::latency_table(latency).c_str(), stdout);
    std::fputs(tools::late_targets_table(late).c_str(), stdout);
  }
  return 0;
}

}  // namespace lxg::cli
