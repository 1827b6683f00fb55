#include "tools/bench-src/report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tools/bench-src/workload.h"

namespace lxg::bench {

bool Facts::load(const std::string& path) {
  std::ifstream f(path);
  if (!f) return false;
  std::string line;
  while (std::getline(f, line)) {
    const auto sp = line.find(' ');
    if (line.empty() || line[0] == '#' || sp == std::string::npos) continue;
    values_[line.substr(0, sp)] = line.substr(sp + 1);
  }
  return true;
}

std::optional<std::string> Facts::text(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::vector<double>> Facts::numbers(const std::string& key) const {
  const auto t = text(key);
  if (!t) return std::nullopt;
  std::istringstream in(*t);
  std::vector<double> v;
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0') return std::nullopt;
    v.push_back(x);
  }
  return v;
}

std::optional<double> Facts::number(const std::string& key) const {
  const auto v = numbers(key);
  if (!v || v->size() != 1) return std::nullopt;
  return (*v)[0];
}

namespace {

ojson text_or_null(const Facts& f, const std::string& key) {
  const auto t = f.text(key);
  return t ? ojson(*t) : ojson(nullptr);
}

// Whole numbers as JSON integers (sizes, counts), others as they are.
ojson num(double v) {
  if (std::floor(v) == v && std::fabs(v) < 9e15) return ojson(static_cast<std::int64_t>(v));
  return ojson(v);
}

ojson number_or_null(const Facts& f, const std::string& key) {
  const auto v = f.number(key);
  return v ? num(*v) : ojson(nullptr);
}

// The ARM figures of one dataset from its "arm.<name>.<stage> C0 CN N ITEMS FRAMES" facts.
ojson arm_figures(const std::string& name, const Facts& facts) {
  ojson arm;
  if (const auto note = facts.text("arm." + name + ".note")) return {{"available", false}, {"note", *note}};
  ojson per_frame, per_packet, raw;
  for (std::size_t i = 0; i < kStageCount; ++i) {
    const StageInfo& info = stage_info(static_cast<Stage>(i));
    const auto v = facts.numbers("arm." + name + "." + info.key);
    if (!v || v->size() != 5 || (*v)[2] <= 0 || (*v)[3] <= 0 || (*v)[4] <= 0)
      return {{"available", false}, {"note", std::string("n/a (no count for stage ") + info.key + ")"}};
    const double c0 = (*v)[0], cn = (*v)[1], n = (*v)[2];
    raw[info.key] = {{"count_reps0", num(c0)}, {"count_repsn", num(cn)}, {"reps", num(n)}, {"items", num((*v)[3])},
                     {"frames", num((*v)[4])}};
    per_frame[info.key] = (cn - c0) / (n * (*v)[4]);
    if (info.per == Per::kPacket) per_packet[info.key] = (cn - c0) / (n * (*v)[3]);
  }
  derive_totals(&per_frame);
  ojson ms;
  for (const char* k : {"pipeline", "image_chain", "total"})
    ms[k] = per_frame[k].get<double>() * kAssumedCpi / (kClockMhz * 1e3);
  arm["available"] = true;
  arm["instructions_per_frame"] = per_frame;
  arm["instructions_per_packet"] = per_packet;
  arm["ms_per_frame_528mhz"] = ms;
  arm["raw"] = raw;
  return arm;
}

// The whole-sweep figures of one dataset counted again on the build with the firmware's point
// layout (-DLXG_WIDE_POINTS=0, tools/bench-src/bench.mk): "armfw.<name>.<stage> C0 CN N ITEMS
// FRAMES" for the default, pipeline and message stages, or "armfw.<name>.note".
ojson arm_fw_points_figures(const std::string& name, const Facts& facts) {
  if (const auto note = facts.text("armfw." + name + ".note")) return {{"available", false}, {"note", *note}};
  double per_frame[3] = {0, 0, 0};
  const char* keys[3] = {"default", "pipeline", "message"};
  for (int i = 0; i < 3; ++i) {
    const auto v = facts.numbers(std::string("armfw.") + name + "." + keys[i]);
    if (!v || v->size() != 5 || (*v)[2] <= 0 || (*v)[4] <= 0)
      return {{"available", false}, {"note", std::string("n/a (no count for stage ") + keys[i] + ")"}};
    per_frame[i] = ((*v)[1] - (*v)[0]) / ((*v)[2] * (*v)[4]);
  }
  return {{"available", true},
          {"instructions_per_frame", {{"default", per_frame[0]}, {"total", per_frame[1] + per_frame[2]}}}};
}

// The emulated node's instructions per sweep, counted in place ("emu.<name> MEAN MAX SWEEPS",
// or "emu.<name>.note" saying why not): the zynq-qemu image's node application under
// qemu-system-arm -icount shift=0, fed the capture through GEM0 (tools/bench, step 5).
ojson emulated_figures(const std::string& name, const Facts& facts) {
  const auto v = facts.numbers("emu." + name);
  if (v && v->size() == 3 && (*v)[2] > 0)
    return {{"available", true},
            {"instructions_per_sweep_mean", num((*v)[0])},
            {"instructions_per_sweep_max", num((*v)[1])},
            {"sweeps", num((*v)[2])}};
  const auto note = facts.text("emu." + name + ".note");
  return {{"available", false}, {"note", note ? *note : std::string("n/a (not run on this capture)")}};
}

void check(ojson* misses, bool ok, const std::string& what) {
  if (!ok) misses->push_back(what);
}

// ---- table ------------------------------------------------------------------------------
constexpr int kLabelWidth = 40;
constexpr int kCellWidth = 12;

std::string grouped(double v) {
  if (!std::isfinite(v)) return "n/a";
  const long long r = std::llround(v);
  std::string s = std::to_string(r < 0 ? -r : r), out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i > 0 && (s.size() - i) % 3 == 0) out += ',';
    out += s[i];
  }
  return (r < 0 ? "-" : "") + out;
}

std::string fixed(double v, int decimals, const char* suffix = "") {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f%s", decimals, v, suffix);
  return buf;
}

struct Table {
  std::vector<std::string> columns;
  std::ostringstream out;

  void row(const std::string& label, const std::vector<std::string>& cells, const std::string& target = "") {
    char buf[64];
    std::snprintf(buf, sizeof buf, "  %-*s", kLabelWidth - 2, label.c_str());
    out << buf;
    for (const std::string& c : cells) {
      std::snprintf(buf, sizeof buf, "%*s", kCellWidth, c.c_str());
      out << buf;
    }
    if (!target.empty()) out << "   " << target;
    out << "\n";
  }
  void section(const std::string& title) { out << title << "\n"; }
  void line(const std::string& text) { out << "  " << text << "\n"; }
};

// A cell per dataset from a JSON pointer into each dataset ("n/a" where it is missing).
std::vector<std::string> cells(const ojson& ds, const std::string& pointer, std::string (*fmt)(double)) {
  std::vector<std::string> c;
  for (const auto& [name, d] : ds.items()) {
    const ojson::json_pointer p(pointer);
    if (d.contains(p) && d.at(p).is_number()) c.push_back(fmt(d.at(p).get<double>()));
    else c.push_back("n/a");
  }
  return c;
}

std::string g(double v) { return grouped(v); }
std::string f2(double v) { return fixed(v, 2); }
std::string x1(double v) { return fixed(v, 1, "x"); }
std::string kps(double v) { return fixed(v / 1000.0, 0, "k"); }

// "ok" when every dataset that has the figure meets it, else the ones that miss.
std::string verdict(const ojson& ds, const std::string& pointer, double limit, bool at_most) {
  std::string missed;
  int seen = 0;
  for (const auto& [name, d] : ds.items()) {
    const ojson::json_pointer p(pointer);
    if (!d.contains(p) || !d.at(p).is_number()) continue;
    ++seen;
    const double v = d.at(p).get<double>();
    if (at_most ? v > limit : v < limit) missed += (missed.empty() ? "" : ", ") + name;
  }
  if (seen == 0) return "n/a";
  return missed.empty() ? "ok" : "MISS: " + missed;
}

}  // namespace

ojson build_report(const std::vector<ojson>& datasets, const Facts& facts) {
  ojson b;
  b["schema"] = 1;
  b["meta"] = {{"commit", text_or_null(facts, "meta.commit")},
               {"date", text_or_null(facts, "meta.date")},
               {"host_cpu", text_or_null(facts, "meta.host_cpu")},
               {"host_cores", number_or_null(facts, "meta.host_cores")},
               {"host_compiler", text_or_null(facts, "meta.host_compiler")},
               {"arm_compiler", text_or_null(facts, "meta.arm_compiler")},
               {"arm_flags", text_or_null(facts, "meta.arm_flags")},
               {"arm_counter", text_or_null(facts, "meta.arm_counter")},
               {"emulated_counter", text_or_null(facts, "meta.emulated_counter")},
               {"image", "160x160 (the default configuration)"}};
  b["assumptions"] = {{"clock_mhz", kClockMhz},
                      {"cpi", kAssumedCpi},
                      {"cpi_note", "assumed for a Cortex-A5 with I- and D-caches on; QEMU counts instructions, not cycles"}};
  b["targets"] = {{"arm_total_instructions_per_frame", kTargetTotalInstructions},
                  {"arm_default_instructions_per_frame", kTargetDefaultInstructions},
                  {"arm_image_chain_instructions_per_frame", kTargetImageChainInstructions},
                  {"arm_ingest_instructions_per_packet", kTargetIngestInstructionsPerPacket},
                  {"host_speedup_vs_opencv_1t", kTargetSpeedupVsOpenCv},
                  {"sama5d3_static_ram_bytes", kTargetStaticRamBytes},
                  {"sama5d3_static_ram_moonshot_bytes", kMoonshotStaticRamBytes}};

  ojson ds = ojson::object();
  std::vector<std::string> order;
  if (const auto o = facts.text("datasets")) {
    std::istringstream in(*o);
    for (std::string n; in >> n;) order.push_back(n);
  }
  for (const ojson& d : datasets) {
    const std::string name = d.at("name").get<std::string>();
    if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
  }
  for (const std::string& name : order) {
    const auto it = std::find_if(datasets.begin(), datasets.end(), [&](const ojson& d) { return d.at("name") == name; });
    if (it == datasets.end()) {
      ds[name] = {{"available", false}, {"note", text_or_null(facts, "missing." + name)}};
      continue;
    }
    ojson d = {{"available", true}};
    d.update(it->at("dataset"));
    d["arm"] = arm_figures(name, facts);
    d["arm_fw_points"] = arm_fw_points_figures(name, facts);
    d["emulated"] = emulated_figures(name, facts);
    ds[name] = d;
  }
  b["datasets"] = ds;

  ojson mem;
  for (const char* board : {"sama5d3", "zynq-qemu"}) {
    const std::string k = std::string("fw.") + board;
    mem[board] = {{"text", number_or_null(facts, k + ".text")},
                  {"data", number_or_null(facts, k + ".data")},
                  {"bss", number_or_null(facts, k + ".bss")}};
  }
  // The sama5d3 image's static RAM and its buffers of 4 KiB or more (tools/mem-table: facts
  // "fw.sama5d3.static BYTES", "fw.sama5d3.buffers N", "fw.sama5d3.buffer.I BYTES NAME").
  mem["sama5d3"]["static_bytes"] = number_or_null(facts, "fw.sama5d3.static");
  ojson buffers = ojson::array();
  if (const auto n = facts.number("fw.sama5d3.buffers")) {
    for (int i = 0; i < static_cast<int>(*n); ++i) {
      const auto t = facts.text("fw.sama5d3.buffer." + std::to_string(i));
      if (!t) continue;
      const auto sp = t->find(' ');
      if (sp == std::string::npos) continue;
      buffers.push_back({{"name", t->substr(sp + 1)}, {"bytes", num(std::strtod(t->c_str(), nullptr))}});
    }
  }
  mem["sama5d3"]["buffers"] = buffers;
  mem["sama5d3"]["buffers_source"] = text_or_null(facts, "fw.sama5d3.buffers_source");
  // The other modes' stacks: "NAME USED SIZE ..." (the firmware's "mode stacks:" line).
  ojson modes = ojson::array();
  if (const auto t = facts.text("fw.stack.modes")) {
    std::istringstream in(*t);
    std::string name;
    double used = 0, size = 0;
    while (in >> name >> used >> size)
      modes.push_back({{"mode", name}, {"high_water_bytes", num(used)}, {"size_bytes", num(size)}});
  }
  mem["stack"] = {{"high_water_bytes", number_or_null(facts, "fw.stack.used")},
                  {"size_bytes", number_or_null(facts, "fw.stack.size")},
                  {"measured_on", "zynq-qemu (qemu-system-arm -M xilinx-zynq-a9), SVC stack painted at reset"},
                  {"after", text_or_null(facts, "fw.stack.after")},
                  {"modes", modes},
                  {"note", text_or_null(facts, "fw.stack.note")}};
  b["memory"] = mem;
  b["explore"] = {{"frame_evaluations_per_s", number_or_null(facts, "explore.rate")},
                  {"note", text_or_null(facts, "explore.note")}};

  ojson misses = ojson::array();
  for (const auto& [name, d] : ds.items()) {
    if (!d.value("available", false)) continue;
    const ojson& arm = d["arm"];
    if (arm.value("available", false)) {
      check(&misses, arm["instructions_per_frame"]["total"].get<double>() <= kTargetTotalInstructions,
            name + ": ARM total instructions per frame");
      check(&misses, arm["instructions_per_frame"]["default"].get<double>() <= kTargetDefaultInstructions,
            name + ": ARM default-mode instructions per frame");
      check(&misses, arm["instructions_per_frame"]["image_chain"].get<double>() <= kTargetImageChainInstructions,
            name + ": ARM image chain instructions per frame");
      check(&misses, arm["instructions_per_packet"]["ingest"].get<double>() <= kTargetIngestInstructionsPerPacket,
            name + ": ARM ingest instructions per packet");
    }
    if (d["opencv"].value("available", false)) {
      check(&misses, d["opencv"]["chain_1t"]["speedup"].get<double>() >= kTargetSpeedupVsOpenCv,
            name + ": speed-up vs OpenCV");
      check(&misses, d["opencv"]["agree"].get<bool>(), name + ": OpenCV results differ");
    }
  }
  if (const auto st = facts.number("fw.sama5d3.static"))
    check(&misses, *st <= kTargetStaticRamBytes, "sama5d3: static RAM over 1 MiB");
  b["checks"] = {{"targets_met", misses.empty()}, {"misses", misses}};
  return b;
}

std::string format_table(const ojson& b) {
  ojson ds = ojson::object();
  std::vector<std::string> absent;
  for (const auto& [name, d] : b["datasets"].items()) {
    if (d.value("available", false)) ds[name] = d;
    else absent.push_back(name + ": " + (d["note"].is_string() ? d["note"].get<std::string>() : "n/a"));
  }
  Table t;
  const ojson& m = b["meta"];
  auto s = [](const ojson& v) { return v.is_string() ? v.get<std::string>() : std::string("?"); };
  t.out << "lxguard make bench: commit " << s(m["commit"]) << ", " << s(m["date"]) << ", image 160 x 160\n";
  t.out << "  host " << s(m["host_cpu"]) << " (" << (m["host_cores"].is_number() ? grouped(m["host_cores"].get<double>()) : "?")
        << " cores), " << s(m["host_compiler"]) << "; ARM " << s(m["arm_compiler"]) << " " << s(m["arm_flags"]) << "\n";
  t.out << "  ARM counts: " << s(m["arm_counter"]) << "\n";
  {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-*s", kLabelWidth, "");
    t.out << buf;
    for (const auto& [name, d] : ds.items()) {
      std::snprintf(buf, sizeof buf, "%*s", kCellWidth, name.c_str());
      t.out << buf;
    }
    t.out << "   target\n";
  }
  t.section("INPUT");
  t.row("frames in state monitor", cells(ds, "/frames/monitor", g));
  t.row("data packets", cells(ds, "/packets", g));
  t.row("CR points per frame (mean)", cells(ds, "/per_frame_mean/cr_points", g));
  t.row("threshold pixels per frame (mean)", cells(ds, "/per_frame_mean/binary_pixels", g));
  t.row("components / objects per frame", [&] {
    std::vector<std::string> c;
    for (const auto& [n, d] : ds.items())
      c.push_back(fixed(d["per_frame_mean"]["components"].get<double>(), 1) + "/" +
                  fixed(d["per_frame_mean"]["objects"].get<double>(), 1));
    return c;
  }());
  for (const auto& [n, d] : ds.items()) t.line(n + ": " + s(d["source"]));
  for (const std::string& a : absent) t.line(a);

  t.section("HOST: median ns per frame (per packet where said)");
  t.row("DEFAULT mode, whole sweep", cells(ds, "/host/ns_per_frame/default", g), "learned + gate + filters + message");
  t.row("golden mode (the paper's), whole sweep", cells(ds, "/host/ns_per_frame/total", g), "pipeline + message");
  t.row("decode per frame", cells(ds, "/host/ns_per_frame/decode", g));
  t.row("decode per packet (all packets)", cells(ds, "/host/ns_per_packet/decode", g));
  t.row("decode packets/s", cells(ds, "/host/packets_per_s/decode", kps));
  t.row("net per Ethernet frame", cells(ds, "/host/ns_per_packet/net", g));
  t.row("ingest per packet (net+decode)", cells(ds, "/host/ns_per_packet/ingest", g));
  t.row("ingest per packet, full circle", cells(ds, "/host/ns_per_packet/ingest_full", g));
  for (const char* k : {"raster", "gaussian", "diff_threshold", "smooth_diff_threshold", "dilate", "label", "detect",
                        "objects", "tracker", "alarm", "message", "pipeline", "gate"}) {
    Stage st;
    find_stage(k, &st);
    t.row(stage_info(st).label, cells(ds, std::string("/host/ns_per_frame/") + k, g));
  }
  t.row("image chain (raster + detect)", cells(ds, "/host/ns_per_frame/image_chain", g));
  t.row("total (pipeline + message)", cells(ds, "/host/ns_per_frame/total", g));

  t.section("OPENCV 4 chain on the same raw images, same run (ns per frame)");
  bool any_ocv = false;
  for (const auto& [n, d] : ds.items()) any_ocv = any_ocv || d["opencv"].value("available", false);
  if (!any_ocv) {
    t.line(ds.empty() ? std::string("n/a") : s(ds.begin().value()["opencv"]["note"]));
  } else {
    const ojson& first = ds.begin().value()["opencv"];
    const std::string mt = grouped(first.value("threads", 0)) + " threads";
    t.row("OpenCV chain, 1 thread", cells(ds, "/opencv/chain_1t/opencv_ns", g));
    t.row("lxguard detect chain, same rounds", cells(ds, "/opencv/chain_1t/lxguard_ns", g));
    t.row("speed-up vs OpenCV, 1 thread", cells(ds, "/opencv/chain_1t/speedup", x1),
          ">= 2x: " + verdict(ds, "/opencv/chain_1t/speedup", kTargetSpeedupVsOpenCv, false));
    t.row("OpenCV chain, " + mt, cells(ds, "/opencv/chain_mt/opencv_ns", g));
    t.row("speed-up vs OpenCV, " + mt, cells(ds, "/opencv/chain_mt/speedup", x1));
    const std::pair<const char*, const char*> kernels[] = {{"gaussian", "GaussianBlur"},
                                                           {"diff_threshold", "absdiff + threshold"},
                                                           {"dilate", "dilate"},
                                                           {"label", "findContours+area+rect"}};
    for (const auto& [key, calls] : kernels)
      t.row(std::string("speed-up: ") + calls, cells(ds, std::string("/opencv/") + key + "/speedup", x1));
    t.row("same components as OpenCV", [&] {
      std::vector<std::string> c;
      for (const auto& [n, d] : ds.items())
        c.push_back(!d["opencv"].value("available", false) ? "n/a" : d["opencv"]["agree"].get<bool>() ? "yes" : "NO");
      return c;
    }());
    t.line("OpenCV " + s(first["version"]) + ": " + s(first["note"]));
  }

  t.section("ARM: exact instructions per frame (per packet where said), qemu-arm");
  t.row("DEFAULT mode, whole sweep", cells(ds, "/arm/instructions_per_frame/default", g),
        "<= 1,500,000: " + verdict(ds, "/arm/instructions_per_frame/default", kTargetDefaultInstructions, true));
  t.row("golden mode (the paper's), whole sweep", cells(ds, "/arm/instructions_per_frame/total", g),
        "pipeline + message (rows below: its stages)");
  t.row("  the same, the firmware's 16-bit points", cells(ds, "/arm_fw_points/instructions_per_frame/default", g),
        "-DLXG_WIDE_POINTS=0 (point.h), as the boards");
  t.row("golden mode, the firmware's 16-bit points", cells(ds, "/arm_fw_points/instructions_per_frame/total", g),
        "-DLXG_WIDE_POINTS=0");
  t.row("decode per frame", cells(ds, "/arm/instructions_per_frame/decode", g));
  t.row("decode per packet (all packets)", cells(ds, "/arm/instructions_per_packet/decode", g));
  t.row("net per Ethernet frame", cells(ds, "/arm/instructions_per_packet/net", g));
  t.row("ingest per 1206-byte packet (net+decode)", cells(ds, "/arm/instructions_per_packet/ingest", g),
        "<= 12,000: " + verdict(ds, "/arm/instructions_per_packet/ingest", kTargetIngestInstructionsPerPacket, true));
  t.row("ingest per packet, full circle", cells(ds, "/arm/instructions_per_packet/ingest_full", g),
        "(worst case: every block in the FoV)");
  for (const char* k : {"raster", "gaussian", "diff_threshold", "smooth_diff_threshold", "dilate", "label", "detect",
                        "objects", "tracker", "alarm", "message", "pipeline", "gate"}) {
    Stage st;
    find_stage(k, &st);
    t.row(stage_info(st).label, cells(ds, std::string("/arm/instructions_per_frame/") + k, g));
  }
  t.row("image chain (raster + detect)", cells(ds, "/arm/instructions_per_frame/image_chain", g),
        "<= 2,000,000: " + verdict(ds, "/arm/instructions_per_frame/image_chain", kTargetImageChainInstructions, true));
  t.row("total (pipeline + message)", cells(ds, "/arm/instructions_per_frame/total", g),
        "<= 3,000,000: " + verdict(ds, "/arm/instructions_per_frame/total", kTargetTotalInstructions, true));
  t.row("ms per frame @ 528 MHz, CPI " + fixed(kAssumedCpi, 1), cells(ds, "/arm/ms_per_frame_528mhz/total", f2),
        "3M instructions: " + fixed(kTargetTotalInstructions * kAssumedCpi / (kClockMhz * 1e3), 1) +
            " ms (paper: 230 ms)");
  for (const auto& [n, d] : ds.items())
    if (!d["arm"].value("available", false)) t.line(n + ": ARM " + s(d["arm"]["note"]));
  t.row("node application per sweep, in place", cells(ds, "/emulated/instructions_per_sweep_mean", g),
        "zynq-qemu image (-Os), qemu-system-arm -icount");
  t.row("  the sweep that cost most", cells(ds, "/emulated/instructions_per_sweep_max", g));
  if (b["meta"]["emulated_counter"].is_string()) t.line("in place: " + s(b["meta"]["emulated_counter"]));

  t.section("MEMORY: firmware sections (bytes; bss includes stacks and the MMU table)");
  for (const char* board : {"sama5d3", "zynq-qemu"}) {
    const ojson& fw = b["memory"][board];
    auto num = [](const ojson& v) { return v.is_number() ? grouped(v.get<double>()) : std::string("n/a"); };
    t.line(std::string(board) + ": text " + num(fw["text"]) + ", data " + num(fw["data"]) + ", bss " + num(fw["bss"]));
  }
  const ojson& ram = b["memory"]["sama5d3"]["static_bytes"];
  if (ram.is_number()) {
    const double v = ram.get<double>();
    t.line("sama5d3 static RAM (data + bss, stacks and MMU table): " + grouped(v) + " bytes; target <= " +
           grouped(kTargetStaticRamBytes) + ": " + (v <= kTargetStaticRamBytes ? "ok" : "MISS") + ", moonshot <= " +
           grouped(kMoonshotStaticRamBytes) + ": " + (v <= kMoonshotStaticRamBytes ? "ok" : "not yet"));
    const ojson& bufs = b["memory"]["sama5d3"]["buffers"];
    t.line("sama5d3 static buffers of 4 KiB or more (" + grouped(static_cast<double>(bufs.size())) + ", " +
           s(b["memory"]["sama5d3"]["buffers_source"]) + "):");
    for (const ojson& buf : bufs) {
      char line[200];
      std::snprintf(line, sizeof line, "  %10s  %s", grouped(buf["bytes"].get<double>()).c_str(),
                    buf["name"].get<std::string>().c_str());
      t.line(line);
    }
  } else {
    t.line("sama5d3 static RAM: n/a (no firmware image measured)");
  }
  const ojson& st = b["memory"]["stack"];
  if (st["high_water_bytes"].is_number())
    t.line("SVC stack high-water mark: " + grouped(st["high_water_bytes"].get<double>()) + " of " +
           grouped(st["size_bytes"].is_number() ? st["size_bytes"].get<double>() : 0) + " bytes (zynq-qemu, " +
           s(st["after"]) + ")");
  else
    t.line("SVC stack high-water mark: n/a (" + s(st["note"]) + ")");
  if (!st["modes"].empty()) {
    std::string line = "other modes' stacks (painted too; they run only the fault report):";
    for (const auto& m : st["modes"])
      line += " " + m["mode"].get<std::string>() + " " + grouped(m["high_water_bytes"].get<double>()) + " of " +
              grouped(m["size_bytes"].get<double>()) + (&m == &st["modes"].back() ? "" : ",");
    t.line(line);
  }

  t.section("EXPLORATION");
  const ojson& ex = b["explore"];
  if (ex["frame_evaluations_per_s"].is_number())
    t.line("lxguard explore: " + grouped(ex["frame_evaluations_per_s"].get<double>()) + " frame-evaluations/s" +
           (ex["note"].is_string() ? " (" + ex["note"].get<std::string>() + ")" : ""));
  else
    t.line("lxguard explore: " + s(ex["note"]));
  t.out << (b["checks"]["targets_met"].get<bool>() ? "targets: all met\n" : "targets: MISSED:\n");
  for (const auto& miss : b["checks"]["misses"]) t.out << "  " << miss.get<std::string>() << "\n";
  return t.out.str();
}

}  // namespace lxg::bench
