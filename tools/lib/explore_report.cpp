#include "tools/lib/explore_report.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace lxg::tools {
namespace {

void append(std::string* s, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void append(std::string* s, const char* fmt, ...) {
  char b[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(b, sizeof b, fmt, ap);
  va_end(ap);
  *s += b;
}

std::string pct(double v) {
  if (std::isnan(v)) return "n/a";
  char b[16];
  std::snprintf(b, sizeof b, "%.2f", 100 * v);
  return b;
}

// "98.20 %", or "n/a" for an undefined rate.
std::string pct_unit(double v) { return std::isnan(v) ? "n/a" : pct(v) + " %"; }

unsigned long long ull(std::uint64_t v) { return static_cast<unsigned long long>(v); }

char marker(std::size_t index, std::size_t chosen, const Confusion& c, std::uint32_t bar) {
  return index == chosen ? '*' : passes_f1_bar(c, bar) ? '+' : ' ';
}

std::string counts(const Confusion& c) {
  char b[96];
  std::snprintf(b, sizeof b, "TP %llu TN %llu FP %llu FN %llu", ull(c.tp), ull(c.tn), ull(c.fp()), ull(c.fn));
  return b;
}

// The settings fixed in a table, for its heading.
std::string fixed_text(const ExploreGrid& g, Param row, Param column, bool per_background) {
  std::string s;
  for (std::size_t p = 0; p < kParamCount; ++p) {
    const Param param = static_cast<Param>(p);
    if (param == row || param == column || (per_background && param == Param::kBackground)) continue;
    if (!s.empty()) s += ", ";
    s += std::string(param_name(param)) + " ";
    for (std::size_t i = 0; i < g.values[p].size(); ++i) s += (i ? "/" : "") + std::to_string(g.values[p][i]);
  }
  return s;
}

}  // namespace

std::string bar_text(std::uint32_t bp) {
  char b[32];
  std::snprintf(b, sizeof b, "%u.%02u %%", bp / 100, bp % 100);
  return b;
}

std::vector<Param> varying_params(const ExploreGrid& g) {
  std::vector<Param> v;
  for (std::size_t p = 0; p < kParamCount; ++p)
    if (g.values[p].size() > 1) v.push_back(static_cast<Param>(p));
  return v;
}

std::string score_table(const ExploreGrid& g, const std::vector<Confusion>& scores, Param row, Param column,
                        std::size_t chosen, std::uint32_t bar) {
  const bool per_background = row != Param::kBackground && column != Param::kBackground;
  const std::size_t blocks = per_background ? g[Param::kBackground].size() : 1;
  std::string s;
  append(&s, "  %s; cells in %%, * chosen, + F1 above %s\n", fixed_text(g, row, column, per_background).c_str(),
         bar_text(bar).c_str());
  for (std::size_t bi = 0; bi < blocks; ++bi) {
    std::array<std::size_t, kParamCount> ax{};
    ax[param_index(Param::kBackground)] = bi;
    if (per_background) append(&s, "  background = %u\n", g[Param::kBackground][bi]);
    if (row == column) {
      append(&s, "  %-10s  %7s %7s %7s %7s   counts\n", param_name(row), "F1", "Sen", "Spec", "Prec");
      for (std::size_t ri = 0; ri < g[row].size(); ++ri) {
        ax[param_index(row)] = ri;
        const std::size_t i = g.index_of(ax);
        const Confusion& c = scores[i];
        append(&s, "  %-10u %c%7s %7s %7s %7s   %s\n", g[row][ri], marker(i, chosen, c, bar), pct(c.f1()).c_str(),
               pct(c.sensitivity()).c_str(), pct(c.specificity()).c_str(), pct(c.precision()).c_str(),
               counts(c).c_str());
      }
      continue;
    }
    append(&s, "  %-10s|", param_name(row));
    for (std::uint32_t v : g[column]) append(&s, " %14s", (std::string(param_name(column)) + " " + std::to_string(v)).c_str());
    append(&s, "\n  %-10s|", "");
    for (std::size_t ci = 0; ci < g[column].size(); ++ci) append(&s, " %6s %6s ", "F1", "Sen");
    s += "\n";
    for (std::size_t ri = 0; ri < g[row].size(); ++ri) {
      ax[param_index(row)] = ri;
      append(&s, "  %-10u|", g[row][ri]);
      for (std::size_t ci = 0; ci < g[column].size(); ++ci) {
        ax[param_index(column)] = ci;
        const std::size_t i = g.index_of(ax);
        const Confusion& c = scores[i];
        append(&s, " %6s %6s%c", pct(c.f1()).c_str(), pct(c.sensitivity()).c_str(), marker(i, chosen, c, bar));
      }
      s += "\n";
    }
  }
  return s;
}

std::string ranked_list(const ExploreGrid& g, const std::vector<Confusion>& scores, std::size_t top,
                        std::uint32_t bar) {
  std::string s;
  append(&s, "  %4s ", "rank");
  for (std::size_t p = 0; p < kParamCount; ++p) append(&s, " %10s", param_name(static_cast<Param>(p)));
  append(&s, "  %7s %7s %7s %7s   counts\n", "F1", "Sen", "Spec", "Prec");
  const std::vector<std::size_t> order = rank_settings(scores, bar);
  for (std::size_t r = 0; r < order.size() && r < top; ++r) {
    const ExploreSetting st = g.at(order[r]);
    const Confusion& c = scores[order[r]];
    append(&s, "  %4zu%c", r + 1, passes_f1_bar(c, bar) ? '+' : ' ');
    for (std::uint32_t v : st.value) append(&s, " %10u", v);
    append(&s, "  %7s %7s %7s %7s   %s\n", pct(c.f1()).c_str(), pct(c.sensitivity()).c_str(),
           pct(c.specificity()).c_str(), pct(c.precision()).c_str(), counts(c).c_str());
  }
  return s;
}

std::string chosen_line(const ExploreGrid& g, const std::vector<Confusion>& scores, const Selection& sel,
                        std::uint32_t bar) {
  std::string s;
  if (scores.empty()) return "  nothing explored\n";
  const Confusion& c = scores[sel.index];
  if (sel.bar_met)
    append(&s, "  %zu of %zu settings have F1 above %s; the highest sensitivity among them:\n", sel.passed,
           scores.size(), bar_text(bar).c_str());
  else
    append(&s, "  NO setting reached F1 above %s (of %zu): chose the best F1 instead:\n", bar_text(bar).c_str(),
           scores.size());
  append(&s, "  chosen: %s\n          F1 %s, sensitivity %s, specificity %s, precision %s; %s\n",
         setting_text(g.at(sel.index)).c_str(), pct_unit(c.f1()).c_str(), pct_unit(c.sensitivity()).c_str(),
         pct_unit(c.specificity()).c_str(), pct_unit(c.precision()).c_str(), counts(c).c_str());
  return s;
}

std::string timing_text(const ExploreTiming& t) {
  std::string s;
  append(&s,
         "timing: decode %.2f s (once); scoring %.2f s on %zu threads (%.2f s CPU); total %.2f s\n"
         "  %zu settings x %zu frames: frame_evaluations = %.0f, frame_evaluations_per_s = %.0f (scoring time)\n",
         t.decode_seconds, t.explore_seconds, t.threads, t.cpu_seconds, t.decode_seconds + t.explore_seconds,
         t.settings, t.frames, t.frame_evaluations(), t.per_second());
  return s;
}

std::string explore_json(const std::string& pcap, const ExploreInput& in, const std::vector<StageResult>& stages,
                         const ExploreSetting& chosen, const ExploreTiming& t) {
  using nlohmann::json;
  auto rate = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };
  auto setting_json = [](const ExploreSetting& st) {
    json j = json::object();
    for (std::size_t p = 0; p < kParamCount; ++p) j[param_name(static_cast<Param>(p))] = st.value[p];
    return j;
  };
  auto score_json = [&](const ExploreSetting& st, const Confusion& c) {
    json j = setting_json(st);
    j["tp"] = c.tp;
    j["tn"] = c.tn;
    j["fp"] = c.fp();
    j["fp_empty"] = c.fp_empty;
    j["fp_nonempty"] = c.fp_nonempty;
    j["fn"] = c.fn;
    j["sensitivity"] = rate(c.sensitivity());
    j["specificity"] = rate(c.specificity());
    j["precision"] = rate(c.precision());
    j["f1"] = rate(c.f1());
    return j;
  };
  json out;
  out["pcap"] = pcap;
  out["frames"] = in.frames.size();
  out["label_frames"] = in.label_frames;
  out["unreported"] = in.unreported;
  json js = json::array();
  for (const StageResult& r : stages) {
    json st;
    st["stage"] = r.stage;
    st["row"] = param_name(r.row);
    st["column"] = param_name(r.column);
    st["f1_bar_pct"] = r.f1_bar_bp / 100.0;
    st["bar_met"] = r.chosen.bar_met;
    st["passed"] = r.chosen.passed;
    st["seconds"] = r.seconds;
    st["chosen"] = score_json(r.grid.at(r.chosen.index), r.scores[r.chosen.index]);
    json cells = json::array();
    for (std::size_t i = 0; i < r.scores.size(); ++i) cells.push_back(score_json(r.grid.at(i), r.scores[i]));
    st["cells"] = std::move(cells);
    js.push_back(std::move(st));
  }
  out["stages"] = std::move(js);
  out["chosen"] = setting_json(chosen);
  out["timing"] = {{"decode_s", t.decode_seconds},  {"scoring_s", t.explore_seconds},  {"scoring_cpu_s", t.cpu_seconds},
                   {"threads", t.threads},          {"settings", t.settings},
                   {"frames", t.frames},            {"frame_evaluations", t.frame_evaluations()},
                   {"frame_evaluations_per_s", t.per_second()}};
  return out.dump(1) + "\n";
}

}  // namespace lxg::tools
