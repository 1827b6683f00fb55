// What `lxguard explore` prints and writes: tables laid out like the paper's Tables 3 to 6
// (F1 and sensitivity per cell), the chosen parameters, a ranked list for large grids, and the
// JSON file of every score.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "tools/lib/explore.h"

namespace lxg::tools {

// One table of a grid whose settings vary in `row` and `column` only, plus the background frame
// (one block per background frame when several are explored). row == column: a list, one line
// per value of `row` with F1, sensitivity, specificity and the counts (the paper's Table 3).
// Cells are "F1 Sen" in percent; `*` marks `chosen`, `+` the other cells whose F1 is above the
// bar.
std::string score_table(const ExploreGrid& grid, const std::vector<Confusion>& scores, Param row,
                        Param column, std::size_t chosen, std::uint32_t f1_bar_bp);

// The settings a grid varies (more than one value), in index order.
std::vector<Param> varying_params(const ExploreGrid& grid);

// The `top` best settings of a grid by the selection rule, one line each with every parameter,
// the four rates and the counts.
std::string ranked_list(const ExploreGrid& grid, const std::vector<Confusion>& scores, std::size_t top,
                        std::uint32_t f1_bar_bp);

// "chosen: ... (F1 .., sensitivity .., specificity .., precision ..; TP .. TN .. FP .. FN ..)",
// and when no setting passed the bar, says so and that the best F1 was taken instead.
std::string chosen_line(const ExploreGrid& grid, const std::vector<Confusion>& scores,
                        const Selection& s, std::uint32_t f1_bar_bp);

// "98.00 %" from hundredths of a percent.
std::string bar_text(std::uint32_t f1_bar_bp);

struct ExploreTiming {
  double decode_seconds = 0;
  double explore_seconds = 0;  // scoring, all stages (wall clock)
  double cpu_seconds = 0;      // scoring, CPU time of all threads
  std::size_t frames = 0;
  std::size_t settings = 0;
  std::size_t threads = 0;
  double frame_evaluations() const { return static_cast<double>(settings) * static_cast<double>(frames); }
  double per_second() const { return explore_seconds > 0 ? frame_evaluations() / explore_seconds : 0; }
};
std::string timing_text(const ExploreTiming& t);

// Every stage (or the one grid) with every cell's counts and rates, the choice, and the timing.
std::string explore_json(const std::string& pcap, const ExploreInput& in, const std::vector<StageResult>& stages,
                         const ExploreSetting& chosen, const ExploreTiming& timing);

}  // namespace lxg::tools
