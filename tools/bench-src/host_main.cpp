// bench-host: the host side of `make bench` (tools/bench drives it; keys in README.md here).
//
//   bench-host synth --out F [--rotations N]
//       writes the synthetic crossing capture (synth.h)
//   bench-host run --name N --capture F [--config C] [--blob B] [--source S] --out J [--min-seconds T]
//       times every stage of the workload (workload.h) and the OpenCV chain on one capture;
//       writes that dataset's figures as JSON to J and, with --blob, the config as the
//       firmware blob the ARM bench reads
//   bench-host report --out bench.json [--facts F] DATASET.json...
//       merges the datasets with the facts tools/bench gathered (ARM counts, firmware sizes,
//       stack, exploration) into bench.json and prints the table
//   bench-host keys BENCH.json
//       prints every key path of a bench.json (dataset names as NAME, stage keys as STAGE)
//   bench-host stages
//       prints the stage keys (workload.h), one a line
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lxguard/site/config.h"
#include "tools/bench-src/harness.h"
#include "tools/bench-src/ocv_chain.h"
#include "tools/bench-src/report.h"
#include "tools/bench-src/synth.h"
#include "tools/bench-src/workload.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"

using namespace lxg;
using namespace lxg::bench;
using json = lxg::bench::ojson;

namespace {

int fail(const std::string& why) {
  std::fprintf(stderr, "bench-host: %s\n", why.c_str());
  return 1;
}

bool read_bytes(const std::string& path, std::vector<std::uint8_t>* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out->assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return !f.bad();
}

bool write_bytes(const std::string& path, const void* data, std::size_t size) {
  std::ofstream f(path, std::ios::binary);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  return static_cast<bool>(f);
}

std::optional<tools::Args> parse(int argc, char** argv, const std::vector<tools::OptionSpec>& specs) {
  std::string error;
  auto a = tools::Args::parse(argc, argv, specs, &error);
  if (!a) std::fprintf(stderr, "bench-host %s: %s\n", argv[0], error.c_str());
  return a;
}

int cmd_synth(int argc, char** argv) {
  auto a = parse(argc, argv, {{"out", "F", "output pcap"}, {"rotations", "N", "rotations (default 40)"}});
  if (!a) return 2;
  std::string error;
  const auto rotations = a->get_int("rotations", 40, 8, 10000, &error);
  if (!rotations || !a->has("out")) return fail(rotations ? "synth: --out is required" : error);
  SynthOptions o;
  o.rotations = static_cast<int>(*rotations);
  const auto pcap = synth_crossing_pcap(o);
  if (!write_bytes(a->get("out"), pcap.data(), pcap.size())) return fail(a->get("out") + ": cannot write");
  return 0;
}

int cmd_run(int argc, char** argv) {
  auto a = parse(argc, argv, {{"name", "N", "dataset name"},
                              {"capture", "F", "pcap or pcapng capture"},
                              {"config", "C", "JSON config (default: the defaults)"},
                              {"blob", "B", "also write the config as the firmware blob here"},
                              {"source", "S", "where the capture comes from (free text)"},
                              {"out", "J", "output JSON"},
                              {"min-seconds", "T", "timed seconds per case, at least (default 0.3)"}});
  if (!a) return 2;
  std::string error;
  const auto min_seconds = a->get_double("min-seconds", 0.3, 0.0, 60.0, &error);
  if (!min_seconds) return fail(error);
  if (!a->has("name") || !a->has("capture") || !a->has("out")) return fail("run: --name, --capture and --out are required");
  // The stage rows time the paper's chain: golden mode unless the config says otherwise (the
  // default config is learned mode).
  Config config;
  config.background.mode = BackgroundMode::kGolden;
  if (a->has("config") && !tools::load_config_file(a->get("config"), &config, &error)) return fail(error);
  if (a->has("blob")) {
    std::uint8_t blob[kConfigBlobBytes];
    const auto n = encode_config_blob(config, MutableByteSpan(blob, sizeof blob));
    if (!n || !write_bytes(a->get("blob"), blob, *n)) return fail(a->get("blob") + ": cannot write the config blob");
  }
  std::vector<std::uint8_t> capture;
  if (!read_bytes(a->get("capture"), &capture)) return fail(a->get("capture") + ": cannot read");
  static Workload work;
  if (!work.load(capture, config, &error) || !work.prepare(0, &error)) return fail(a->get("capture") + ": " + error);

  const CaptureStats& st = work.stats();
  json d;
  d["source"] = a->get("source", a->get("capture"));
  d["capture"] = a->get("capture");
  d["config"] = json::parse(tools::config_to_json(config, -1));
  d["frames"] = {{"monitor", st.monitor_frames}, {"decode", st.decode_frames}, {"pipeline", st.pipeline_frames}};
  d["packets"] = st.data_packets;
  d["ethernet_frames"] = st.ethernet_frames;
  d["per_frame_mean"] = {{"cr_points", st.cr_points},
                         {"binary_pixels", st.binary_pixels},
                         {"components", st.components},
                         {"objects", st.objects}};
  json per_frame, per_frame_min, per_packet, reps;
  for (std::size_t i = 0; i < kStageCount; ++i) {
    const auto s = static_cast<Stage>(i);
    const StageInfo& info = stage_info(s);
    std::uint64_t sink = 0;
    const Timing t = time_per_item([&] { sink += work.run(s); }, 1, 2, 15, *min_seconds);
    keep(sink);
    per_frame[info.key] = t.median_ns / static_cast<double>(work.frames(s));
    per_frame_min[info.key] = t.min_ns / static_cast<double>(work.frames(s));
    if (info.per == Per::kPacket) per_packet[info.key] = t.median_ns / static_cast<double>(work.items(s));
    reps[info.key] = t.repetitions;
  }
  derive_totals(&per_frame);
  derive_totals(&per_frame_min);
  json host = {{"ns_per_frame", per_frame},
               {"ns_per_packet", per_packet},
               {"ns_per_frame_min", per_frame_min},
               {"repetitions", reps}};
  host["packets_per_s"] = {{"decode", 1e9 / per_packet["decode"].get<double>()},
                           {"ingest", 1e9 / per_packet["ingest"].get<double>()},
                           {"ingest_full", 1e9 / per_packet["ingest_full"].get<double>()}};
  d["host"] = host;

  const OcvFigures o = bench_opencv(work, *min_seconds);
  json ocv = {{"available", o.available}, {"note", o.note}};
  if (o.available) {
    const auto pair = [](const OcvPair& p) {
      return json{{"opencv_ns", p.opencv_ns}, {"lxguard_ns", p.lxguard_ns}, {"speedup", p.opencv_ns / p.lxguard_ns}};
    };
    ocv.update({{"version", o.version},
                {"threads", o.threads},
                {"agree", o.agree},
                {"mismatch", o.mismatch},
                {"chain_1t", pair(o.chain_1t)},
                {"chain_mt", pair(o.chain_mt)},
                {"gaussian", pair(o.gaussian)},
                {"diff_threshold", pair(o.diff_threshold)},
                {"dilate", pair(o.dilate)},
                {"label", pair(o.label)}});
  }
  d["opencv"] = ocv;
  json out = {{"name", a->get("name")}, {"dataset", d}};
  std::ofstream f(a->get("out"));
  f << out.dump(2) << "\n";
  if (!f) return fail(a->get("out") + ": cannot write");
  return 0;
}

int cmd_report(int argc, char** argv) {
  auto a = parse(argc, argv, {{"out", "J", "bench.json to write"}, {"facts", "F", "facts gathered by tools/bench"}});
  if (!a) return 2;
  if (!a->has("out")) return fail("report: --out is required");
  std::vector<json> datasets;
  for (const std::string& p : a->positional()) {
    std::ifstream f(p);
    if (!f) return fail(p + ": cannot read");
    try {
      datasets.push_back(json::parse(f));
    } catch (const std::exception& e) {
      return fail(p + ": " + e.what());
    }
  }
  Facts facts;
  if (a->has("facts") && !facts.load(a->get("facts"))) return fail(a->get("facts") + ": cannot read");
  const json bench = build_report(datasets, facts);
  std::ofstream f(a->get("out"));
  f << bench.dump(2) << "\n";
  if (!f) return fail(a->get("out") + ": cannot write");
  std::fputs(format_table(bench).c_str(), stdout);
  return 0;
}

// Every leaf of a bench.json as a dotted path, dataset names as NAME and stage keys of the
// per-stage objects as STAGE, each path once, in order: what README.md documents.
void leaf_paths(const json& j, const std::string& path, const std::string& parent, std::vector<std::string>* out) {
  static const char* kStageMaps[] = {"ns_per_frame",          "ns_per_packet",           "ns_per_frame_min", "repetitions",
                                     "instructions_per_frame", "instructions_per_packet", "raw"};
  if (!j.is_object() || path == "datasets.NAME.config") {  // the config: ARCHITECTURE.md's format
    if (std::find(out->begin(), out->end(), path) == out->end()) out->push_back(path);
    return;
  }
  const bool stage_map = std::find(std::begin(kStageMaps), std::end(kStageMaps), parent) != std::end(kStageMaps);
  for (const auto& [key, value] : j.items()) {
    Stage st;
    std::string k = key;
    if (parent == "datasets" && path == "datasets") k = "NAME";
    else if (stage_map && find_stage(key, &st)) k = "STAGE";
    if (path.empty() && key == "datasets") {
      leaf_paths(value, "datasets", "datasets", out);
      continue;
    }
    leaf_paths(value, path.empty() ? k : path + "." + k, key, out);
  }
}

int cmd_keys(int argc, char** argv) {
  if (argc != 2) return fail("usage: bench-host keys BENCH.json");
  std::ifstream f(argv[1]);
  if (!f) return fail(std::string(argv[1]) + ": cannot read");
  json j;
  try {
    j = json::parse(f);
  } catch (const std::exception& e) {
    return fail(std::string(argv[1]) + ": " + e.what());
  }
  std::vector<std::string> paths;
  for (const auto& [key, value] : j.items()) {
    if (key == "datasets") {
      for (const auto& [name, d] : value.items()) leaf_paths(d, "datasets.NAME", "NAME", &paths);
    } else {
      leaf_paths(value, key, key, &paths);
    }
  }
  for (const std::string& p : paths) std::printf("%s\n", p.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "synth") return cmd_synth(argc - 1, argv + 1);
  if (cmd == "run") return cmd_run(argc - 1, argv + 1);
  if (cmd == "report") return cmd_report(argc - 1, argv + 1);
  if (cmd == "keys") return cmd_keys(argc - 1, argv + 1);
  if (cmd == "stages") {
    for (std::size_t i = 0; i < kStageCount; ++i) std::printf("%s\n", stage_info(static_cast<Stage>(i)).key);
    return 0;
  }
  std::fprintf(stderr,
               "usage: bench-host synth --out F [--rotations N]\n"
               "       bench-host run --name N --capture F [--config C] [--blob B] [--source S] --out J [--min-seconds T]\n"
               "       bench-host report --out bench.json [--facts F] DATASET.json...\n"
               "       bench-host keys BENCH.json    (every key path, as README.md lists them)\n"
               "       bench-host stages             (the stage keys, one a line)\n");
  return 2;
}
