#include "lxguard/image/ccl.h"

namespace lxg {
namespace {

using S = CclScratch;

std::uint32_t find_root(S::Label* label, std::uint32_t x) {
  while (label[x] != x) {
    label[x] = label[label[x]];  // path halving; parents only ever point to smaller indices
    x = label[x];
  }
  return x;
}

// Links the larger root under the smaller, so a root is always its set's first run.
void unite(S::Label* label, std::uint32_t a, std::uint32_t b) {
  a = find_root(label, a);
  b = find_root(label, b);
  if (a < b) label[b] = static_cast<S::Label>(a);
  else if (b < a) label[a] = static_cast<S::Label>(b);
}

// Row y's runs, alternating background and foreground. Both passes call it, so a run's index
// is the same in each.
void row_runs(const BitImage& img, std::size_t y, S::RowRuns* out) {
  const std::size_t width = img.width;
  const std::uint32_t* bits = img.row(y);
  bool fg = bits[0] & 1u;
  out->first_bg = fg ? 0 : 1;
  std::uint32_t n = 0;
  std::size_t x = 0;
  while (x < width) {
    const std::size_t end = fg ? bit_row_next_clear(bits, width, x) : bit_row_next_set(bits, width, x);
    out->x0[n] = static_cast<S::Column>(x);
    out->x1[n] = static_cast<S::Column>(end - 1);
    ++n;
    x = end;
    fg = !fg;
  }
  out->n = n;
}

// The run of `row` that contains column x.
std::uint32_t run_at(const S::RowRuns& row, unsigned x) {
  std::uint32_t lo = 0, hi = row.n;  // invariant: x0[lo] <= x, answer in [lo, hi)
  while (hi - lo > 1) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    if (row.x0[mid] <= x) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Pass 1 for row y (runs `cur`, global indices from `begin`; the row above is `prev`, from
// `prev_begin`): unions to the row above (8-connected foreground, 4-connected background) and
// of border background to "outside".
void unite_row(const S::RowRuns& cur, std::uint32_t begin, const S::RowRuns* prev,
               std::uint32_t prev_begin, bool edge_row, std::size_t width, S::Label* label) {
  for (std::uint32_t i = 0; i < cur.n; ++i) {
    label[begin + i] = static_cast<S::Label>(begin + i);
    if (!cur.fg(i) && (edge_row || cur.x0[i] == 0 || cur.x1[i] + 1u == width)) unite(label, begin + i, 0);
  }
  if (prev == nullptr) return;
  std::uint32_t p = 0;
  for (std::uint32_t i = 0; i < cur.n; ++i) {
    const bool fg = cur.fg(i);
    const int reach = fg ? 1 : 0;  // diagonal contact joins foreground only
    const int lo = cur.x0[i] - reach, hi = cur.x1[i] + reach;
    while (p < prev->n && prev->x1[p] < lo) ++p;
    for (std::uint32_t q = p; q < prev->n && prev->x0[q] <= hi; ++q)
      if (prev->fg(q) == fg) unite(label, begin + i, prev_begin + q);
  }
}

// 2 x contourArea contribution of the 2 x 2 windows between filled run [a, b] of a row and
// filled run [c, d] of the next row (same component): full windows count 2, windows with
// three pixels in the component count 1 (the four ways of missing one corner).
std::uint32_t window_area_x2(int a, int b, int c, int d) {
  const int lo = a > c ? a : c, hi = b < d ? b : d;
  std::uint32_t area = hi > lo ? 2u * static_cast<std::uint32_t>(hi - lo) : 0u;
  area += (a <= d && d < b) + (a < c && c <= b) + (c <= b && b < d) + (c < a && a <= d);
  return area;
}

// A row's finished runs merged into maximal runs of one reported component's filled region.
std::size_t filled_runs(const S::RowRuns& row, const S::Label* info, S::FilledRun* out) {
  std::size_t n = 0;
  for (std::uint32_t i = 0; i < row.n; ++i) {
    const std::uint16_t slot = static_cast<std::uint16_t>(info[i] & ~S::kOwn);
    if (slot >= kMaxComponents) continue;
    if (n > 0 && out[n - 1].slot == slot && out[n - 1].x1 + 1u == row.x0[i]) {
      out[n - 1].x1 = row.x1[i];
    } else {
      out[n++] = S::FilledRun{row.x0[i], row.x1[i], slot};
    }
  }
  return n;
}

// Adds the areas between two adjacent rows' filled runs to their slots.
void add_areas(const S::FilledRun* a, std::size_t na, const S::FilledRun* b, std::size_t nb,
               Component* slots) {
  std::size_t i = 0, j = 0;
  while (i < na && j < nb) {
    if (a[i].x1 < b[j].x0) {
      ++i;
    } else if (b[j].x1 < a[i].x0) {
      ++j;
    } else {
      if (a[i].slot == b[j].slot)
        slots[a[i].slot].area_x2 += window_area_x2(a[i].x0, a[i].x1, b[j].x0, b[j].x1);
      if (a[i].x1 < b[j].x1) ++i;
      else ++j;
    }
  }
}

// A reported component's box and pixel count grown by its own foreground run [x0, x1] of row y.
void add_run(Component& c, unsigned x0, unsigned x1, std::uint16_t row) {
  if (c.pixels == 0) {
    c.x = static_cast<std::uint16_t>(x0);
    c.y = row;
    c.w = static_cast<std::uint16_t>(x1 - x0 + 1);
    c.h = 1;
  } else {
    const unsigned right_old = c.x + c.w - 1u;
    const unsigned left = c.x < x0 ? c.x : x0;
    const unsigned right = right_old > x1 ? right_old : x1;
    c.x = static_cast<std::uint16_t>(left);
    c.w = static_cast<std::uint16_t>(right - left + 1);
    c.h = static_cast<std::uint16_t>(row - c.y + 1);
  }
  c.pixels += x1 - x0 + 1;
}

}  // namespace

Status find_external_components(const BitImage& image, CclScratch* scratch, ComponentList* out,
                                CclStats* stats) {
  if (image.width == 0 || image.height == 0 || image.width > kMaxImageWidth ||
      image.height > kMaxImageHeight)
    return Status(StatusCode::kInvalidArgument, "ccl: bad image size");
  if (scratch == nullptr || out == nullptr)
    return Status(StatusCode::kInvalidArgument, "ccl: no scratch or output");
  S& s = *scratch;
  out->clear();
  const std::size_t height = image.height, width = image.width;

  // Pass 1: runs and unions. Run 0 is the outside (background beyond the border).
  s.label[0] = 0;
  std::uint32_t begin = 1, prev_begin = 0;
  for (std::size_t y = 0; y < height; ++y) {
    S::RowRuns& cur = s.rows[y & 1];
    row_runs(image, y, &cur);
    unite_row(cur, begin, y == 0 ? nullptr : &s.rows[(y - 1) & 1], prev_begin, y == 0 || y + 1 == height,
              width, s.label);
    prev_begin = begin;
    begin += cur.n;
  }
  const std::uint32_t nruns = begin;

  // Pass 2, in raster order. A run's parent is an earlier run, whose label is already its info;
  // a root starts a new component, placed in the nesting tree by the finished run above its
  // first pixel. The outside is the only component whose info is kNone (a background
  // component's first pixel has foreground above it, or it would not be first), so "the run
  // above is the outside" is "its info is kNone".
  CclStats st;
  st.runs = nruns - 1;
  std::uint32_t nslots = 0;
  s.label[0] = S::kNone;
  std::size_t nfilled_prev = 0;
  begin = 1;
  prev_begin = 0;
  for (std::size_t y = 0; y < height; ++y) {
    S::RowRuns& cur = s.rows[y & 1];
    const S::RowRuns& prev = s.rows[(y + 1) & 1];
    row_runs(image, y, &cur);
    S::Label* info = s.label + begin;
    const S::Label* prev_info = s.label + prev_begin;
    const std::uint16_t row = static_cast<std::uint16_t>(y);
    for (std::uint32_t i = 0; i < cur.n; ++i) {
      const std::uint32_t r = begin + i;
      const bool fg = cur.fg(i);
      if (s.label[r] != r) {
        s.label[r] = s.label[s.label[r]];
      } else {
        // Foreground on row 0 has the outside above it; background on row 0 was joined to it.
        const std::uint16_t above =
            y == 0 ? S::kNone : static_cast<std::uint16_t>(prev_info[run_at(prev, cur.x0[i])]);
        if (fg) ++st.components;
        if (fg && above == S::kNone) {
          ++st.external;
          if (nslots < kMaxComponents) {
            s.label[r] = static_cast<S::Label>(nslots | S::kOwn);
            s.slots[nslots++] = Component{};
          } else {
            s.label[r] = S::kOverflow | S::kOwn;
            ++st.overflow;
          }
        } else {
          s.label[r] = static_cast<S::Label>(above & ~S::kOwn);  // belongs to its encloser
        }
      }
      // Boxes and pixel counts from each reported component's own foreground runs.
      const std::uint16_t own = static_cast<std::uint16_t>(s.label[r]);
      if (fg && (own & S::kOwn) && (own & ~S::kOwn) < kMaxComponents)
        add_run(s.slots[own & ~S::kOwn], cur.x0[i], cur.x1[i], row);
    }
    // Areas, over the filled runs of this row and the one above.
    S::FilledRun* filled = s.filled[y & 1];
    const std::size_t nfilled = filled_runs(cur, info, filled);
    if (y > 0) add_areas(s.filled[(y + 1) & 1], nfilled_prev, filled, nfilled, s.slots);
    nfilled_prev = nfilled;
    prev_begin = begin;
    begin += cur.n;
  }

  for (std::uint32_t k = nslots; k > 0; --k) out->push_back(s.slots[k - 1]).ignore();
  if (stats) *stats = st;
  if (st.overflow > 0)
    return Status(StatusCode::kResourceExhausted,
                  "ccl: more external components than kMaxComponents");
  return Status::ok();
}

Status find_external_components(ConstImageView image, CclScratch* scratch, ComponentList* out,
                                CclStats* stats) {
  if (scratch == nullptr) return Status(StatusCode::kInvalidArgument, "ccl: no scratch");
  LXG_TRY(pack_bits(image, &scratch->packed));
  return find_external_components(scratch->packed, scratch, out, stats);
}

}  // namespace lxg
