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

// The run of [begin, end) (one row, sorted, covering the row) that contains column x.
std::uint32_t run_at(const S& s, std::uint32_t begin, std::uint32_t end, unsigned x) {
  std::uint32_t lo = begin, hi = end;  // invariant: x0[lo] <= x, answer in [lo, hi)
  while (hi - lo > 1) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    if (s.x0[mid] <= x) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Runs of row y, alternating background and foreground, with their unions to the row above
// (8-connected foreground, 4-connected background) and of border background to "outside".
void label_row(const BitImage& img, std::size_t y, S& s, std::uint32_t* nruns) {
  const std::size_t width = img.width;
  const std::uint32_t* bits = img.row(y);
  const std::uint32_t begin = *nruns;
  std::uint32_t n = begin;
  std::size_t x = 0;
  while (x < width) {
    const bool fg = (bits[x >> 5] >> (x & 31)) & 1u;
    const std::size_t end = fg ? bit_row_next_clear(bits, width, x) : bit_row_next_set(bits, width, x);
    s.x0[n] = static_cast<S::Column>(x);
    s.x1[n] = static_cast<S::Column>(end - 1);
    s.fg[n] = fg;
    s.label[n] = static_cast<S::Label>(n);
    ++n;
    x = end;
  }
  *nruns = n;
  s.row_start[y + 1] = n;

  const bool edge_row = y == 0 || y + 1 == img.height;
  for (std::uint32_t r = begin; r < n; ++r)
    if (!s.fg[r] && (edge_row || s.x0[r] == 0 || s.x1[r] + 1u == width)) unite(s.label, r, 0);
  if (y == 0) return;

  std::uint32_t p = s.row_start[y - 1];
  const std::uint32_t pend = begin;
  for (std::uint32_t r = begin; r < n; ++r) {
    const int reach = s.fg[r] ? 1 : 0;  // diagonal contact joins foreground only
    const int lo = s.x0[r] - reach, hi = s.x1[r] + reach;
    while (p < pend && s.x1[p] < lo) ++p;
    for (std::uint32_t q = p; q < pend && s.x0[q] <= hi; ++q)
      if (s.fg[q] == s.fg[r]) unite(s.label, r, q);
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

// Row y's runs merged into maximal runs of one reported component's filled region.
std::size_t filled_runs(const S& s, std::size_t y, S::FilledRun* out) {
  std::size_t n = 0;
  for (std::uint32_t r = s.row_start[y]; r < s.row_start[y + 1]; ++r) {
    const std::uint16_t slot = s.info[s.label[r]] & ~S::kOwn;
    if (slot >= kMaxComponents) continue;
    if (n > 0 && out[n - 1].slot == slot && out[n - 1].x1 + 1u == s.x0[r]) {
      out[n - 1].x1 = s.x1[r];
    } else {
      out[n++] = S::FilledRun{s.x0[r], s.x1[r], slot};
    }
  }
  return n;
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
  const std::size_t height = image.height;

  // Pass 1: runs and unions. Run 0 is the outside (background beyond the border).
  s.x0[0] = s.x1[0] = 0;
  s.fg[0] = 0;
  s.label[0] = 0;
  std::uint32_t nruns = 1;
  s.row_start[0] = 1;
  for (std::size_t y = 0; y < height; ++y) label_row(image, y, s, &nruns);

  // Pass 2, in raster order: dense component numbers (a run's parent is an earlier run, whose
  // label is already its component number), and for each new component its place in the
  // nesting tree from the run just above its first run.
  CclStats st;
  st.runs = nruns - 1;
  std::uint32_t ncomp = 0, nslots = 0;
  std::size_t y = 0;
  for (std::uint32_t r = 0; r < nruns; ++r) {
    while (r > 0 && r >= s.row_start[y + 1]) ++y;
    if (s.label[r] != r) {
      s.label[r] = s.label[s.label[r]];
      continue;
    }
    const std::uint32_t id = ncomp++;
    s.label[r] = static_cast<S::Label>(id);
    if (r == 0) {
      s.info[id] = S::kNone;
      continue;
    }
    // Foreground on row 0 has the outside above it; background on row 0 was joined to it.
    const std::uint32_t parent =
        y == 0 ? 0 : s.label[run_at(s, s.row_start[y - 1], s.row_start[y], s.x0[r])];
    if (s.fg[r]) ++st.components;
    if (s.fg[r] && parent == 0) {
      ++st.external;
      if (nslots < kMaxComponents) {
        s.info[id] = static_cast<std::uint16_t>(nslots | S::kOwn);
        s.slots[nslots++] = Component{};
      } else {
        s.info[id] = S::kOverflow | S::kOwn;
        ++st.overflow;
      }
    } else {
      s.info[id] = s.info[parent] & ~S::kOwn;  // a hole or nested component belongs to its encloser
    }
  }

  // Pass 3: boxes and pixel counts from each reported component's own foreground runs.
  y = 0;
  for (std::uint32_t r = 1; r < nruns; ++r) {
    while (r >= s.row_start[y + 1]) ++y;
    const std::uint16_t info = s.info[s.label[r]];
    if (!s.fg[r] || !(info & S::kOwn)) continue;
    const std::uint16_t slot = info & ~S::kOwn;
    if (slot >= kMaxComponents) continue;
    Component& c = s.slots[slot];
    const std::uint16_t row = static_cast<std::uint16_t>(y);
    if (c.pixels == 0) {
      c.x = s.x0[r];
      c.y = row;
      c.w = static_cast<std::uint16_t>(s.x1[r] - s.x0[r] + 1);
      c.h = 1;
    } else {
      const std::uint16_t left = c.x < s.x0[r] ? c.x : s.x0[r];
      const std::uint16_t right = c.x + c.w - 1 > s.x1[r] ? static_cast<std::uint16_t>(c.x + c.w - 1) : s.x1[r];
      c.x = left;
      c.w = static_cast<std::uint16_t>(right - left + 1);
      c.h = static_cast<std::uint16_t>(row - c.y + 1);
    }
    c.pixels += static_cast<std::uint32_t>(s.x1[r] - s.x0[r] + 1);
  }

  // Pass 4: areas, over the filled runs of each pair of adjacent rows.
  std::size_t na = height > 0 ? filled_runs(s, 0, s.filled[0]) : 0;
  for (std::size_t yy = 0; yy + 1 < height; ++yy) {
    const S::FilledRun* a = s.filled[yy & 1];
    S::FilledRun* b = s.filled[(yy + 1) & 1];
    const std::size_t nb = filled_runs(s, yy + 1, b);
    std::size_t i = 0, j = 0;
    while (i < na && j < nb) {
      if (a[i].x1 < b[j].x0) {
        ++i;
      } else if (b[j].x1 < a[i].x0) {
        ++j;
      } else {
        if (a[i].slot == b[j].slot)
          s.slots[a[i].slot].area_x2 += window_area_x2(a[i].x0, a[i].x1, b[j].x0, b[j].x1);
        if (a[i].x1 < b[j].x1) ++i;
        else ++j;
      }
    }
    na = nb;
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
