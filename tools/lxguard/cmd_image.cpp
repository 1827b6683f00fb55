// lxguard image OP: one image kernel on PGM files, bit-exact to the OpenCV call it replaces, so
// anyone can hold a kernel against their own OpenCV script.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lxguard/image/ccl.h"
#include "lxguard/image/dilate.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "lxguard/base/limits.h"
#include "lxguard/image/raster.h"
#include "tools/lib/args.h"
#include "tools/lib/pgm.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

using tools::OptionSpec;
using tools::PgmImage;

struct Op {
  const char* name;
  int (*run)(int argc, char** argv);
  const char* synopsis;
  const char* summary;
};

int fail(const char* op, const std::string& why, int code = 2) {
  std::fflush(stdout);  // results already printed come first
  std::fprintf(stderr, "lxguard image %s: %s\n", op, why.c_str());
  return code;
}

// Reads a PGM that the kernels can take (1x1 .. the compile-time maximum).
bool load(const char* op, const std::string& path, PgmImage* img) {
  std::string error;
  if (!tools::read_pgm(path, img, &error)) {
    fail(op, error);
    return false;
  }
  if (img->width > static_cast<int>(kMaxImageWidth) || img->height > static_cast<int>(kMaxImageHeight)) {
    fail(op, path + ": " + std::to_string(img->width) + "x" + std::to_string(img->height) +
                 " is larger than the kernels take (" + std::to_string(kMaxImageWidth) + "x" +
                 std::to_string(kMaxImageHeight) + ")");
    return false;
  }
  return true;
}

int save(const char* op, const std::string& path, const PgmImage& img) {
  std::string error;
  if (!tools::write_pgm(path, img, &error)) return fail(op, error, 1);
  return 0;
}

bool positional(const char* op, const tools::Args& args, std::size_t n, const char* what) {
  if (args.positional().size() == n) return true;
  fail(op, std::string("expected ") + what + " (see --help)");
  return false;
}

std::optional<tools::Args> parse(int argc, char** argv, const Op& op, std::vector<OptionSpec> specs,
                                 int* code) {
  return tools::parse_or_exit(argc, argv, op.synopsis, op.summary, std::move(specs), code);
}

const Op& op_named(const char* name);

using Kernel = std::function<Status(ConstImageView in, ImageView out)>;

// An IN OUT operation: `bind` reads the options into the kernel to run (or sets *error), then
// IN is read, the kernel writes an image of its size, and OUT is written.
template <typename Bind>
int unary(int argc, char** argv, const Op& op, std::vector<OptionSpec> specs, Bind bind) {
  int code = 0;
  auto args = parse(argc, argv, op, std::move(specs), &code);
  if (!args) return code;
  std::string error;
  const Kernel kernel = bind(*args, &error);
  if (!kernel) return fail(op.name, error);
  if (!positional(op.name, *args, 2, "IN OUT")) return 2;
  PgmImage in;
  if (!load(op.name, args->positional()[0], &in)) return 2;
  PgmImage out(in.width, in.height);
  const Status st = kernel(in.view(), out.view());
  if (!st) return fail(op.name, st.reason(), 1);
  return save(op.name, args->positional()[1], out);
}

// A required integer option in [lo, hi].
std::optional<std::int64_t> required_int(const tools::Args& args, const char* name, std::int64_t lo,
                                         std::int64_t hi, std::string* error) {
  if (!args.has(name)) {
    *error = std::string("--") + name + " is required (see --help)";
    return std::nullopt;
  }
  return args.get_int(name, 0, lo, hi, error);
}

int run_gaussian(int argc, char** argv) {
  return unary(argc, argv, op_named("gaussian"), {}, [](const tools::Args&, std::string*) -> Kernel {
    return [](ConstImageView in, ImageView out) {
      static GaussianScratch scratch;
      return gaussian11(in, out, &scratch);
    };
  });
}

int run_threshold(int argc, char** argv) {
  return unary(argc, argv, op_named("threshold"), {{"t", "T", "threshold 0..255: out = in > T ? 255 : 0 (required)"}},
               [](const tools::Args& args, std::string* error) -> Kernel {
                 const auto t = required_int(args, "t", 0, 255, error);
                 if (!t) return nullptr;
                 return [t = static_cast<std::uint8_t>(*t)](ConstImageView in, ImageView out) { return threshold(in, t, out); };
               });
}

int run_dilate(int argc, char** argv) {
  return unary(argc, argv, op_named("dilate"), {{"n", "N", "iterations of the 3x3 rectangle, 0..1000 (required)"}},
               [](const tools::Args& args, std::string* error) -> Kernel {
                 const auto n = required_int(args, "n", 0, 1000, error);
                 if (!n) return nullptr;
                 return [n = static_cast<unsigned>(*n)](ConstImageView in, ImageView out) {
                   static DilateScratch scratch;
                   return dilate(in, out, n, &scratch);
                 };
               });
}

int run_absdiff(int argc, char** argv) {
  const Op& op = op_named("absdiff");
  int code = 0;
  auto args = parse(argc, argv, op, {}, &code);
  if (!args) return code;
  if (!positional(op.name, *args, 3, "A B OUT")) return 2;
  PgmImage a, b;
  if (!load(op.name, args->positional()[0], &a) || !load(op.name, args->positional()[1], &b)) return 2;
  if (a.width != b.width || a.height != b.height)
    return fail(op.name, args->positional()[0] + " is " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                             " but " + args->positional()[1] + " is " + std::to_string(b.width) + "x" +
                             std::to_string(b.height));
  PgmImage out(a.width, a.height);
  const Status st = absdiff(a.view(), b.view(), out.view());
  if (!st) return fail(op.name, st.reason(), 1);
  return save(op.name, args->positional()[2], out);
}

int run_contours(int argc, char** argv) {
  const Op& op = op_named("contours");
  int code = 0;
  auto args = parse(argc, argv, op, {}, &code);
  if (!args) return code;
  if (!positional(op.name, *args, 1, "IN")) return 2;
  PgmImage in;
  if (!load(op.name, args->positional()[0], &in)) return 2;
  static CclScratch scratch;
  ComponentList list;
  CclStats stats;
  const Status st = find_external_components(in.view(), &scratch, &list, &stats);
  if (!st && st.code() != StatusCode::kResourceExhausted) return fail(op.name, st.reason(), 1);
  nlohmann::json comps = nlohmann::json::array();
  for (const Component& c : list)
    comps.push_back({{"box", {c.x, c.y, c.w, c.h}},
                     {"pixels", c.pixels},
                     {"area", c.area_x2 / 2.0},
                     {"area_x2", c.area_x2}});
  const nlohmann::json out = {{"width", in.width}, {"height", in.height}, {"components", comps},
                              {"overflow", stats.overflow}};
  std::printf("%s\n", out.dump().c_str());
  if (!st)
    return fail(op.name, std::to_string(stats.external) + " components, more than the " +
                             std::to_string(kMaxComponents) + " kept (the first in raster order are listed)",
                1);
  return 0;
}

// "MIN,MAX" as two integers.
bool parse_range(const tools::Args& args, const char* name, std::int64_t lo_default, std::int64_t hi_default,
                 std::int64_t* lo, std::int64_t* hi, std::string* error) {
  *lo = lo_default;
  *hi = hi_default;
  if (!args.has(name)) return true;
  const std::string v = args.get(name);
  const auto comma = v.find(',');
  char* end1 = nullptr;
  char* end2 = nullptr;
  errno = 0;
  if (comma != std::string::npos) {
    const std::string a = v.substr(0, comma), b = v.substr(comma + 1);
    *lo = std::strtoll(a.c_str(), &end1, 10);
    *hi = std::strtoll(b.c_str(), &end2, 10);
    if (errno == 0 && !a.empty() && !b.empty() && *end1 == '\0' && *end2 == '\0' &&
        *lo >= -1000000 && *hi <= 1000000)
      return true;
  }
  *error = std::string("--") + name + ": expected MIN,MAX in integers, got '" + v + "'";
  return false;
}

bool parse_int_field(const std::string& s, std::int64_t* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtoll(s.c_str(), &end, 10);
  return errno == 0 && *end == '\0';
}

int run_raster(int argc, char** argv) {
  const Op& op = op_named("raster");
  int code = 0;
  auto args = parse(argc, argv, op,
                    {{"points", "CSV", "decoded points (lxguard decode), header frame,laser,azimuth_cdeg,... (required)"},
                     {"frame", "N", "frame to draw (default: the first frame in the file)"},
                     {"cr-x", "MIN,MAX", "critical region x extent in mm (default -12500,12500)"},
                     {"cr-y", "MIN,MAX", "critical region y extent in mm (default 3000,14000)"},
                     {"cr-z", "MIN,MAX", "critical region z extent in mm (default -1700,2300)"},
                     {"fov", "START,END", "field of view [START, END) in 0.01 deg, crossing 0 when START > END (default 27000,9000; 0,36000 = all)"},
                     {"width", "W", "image width, 1..256 (default 160)"},
                     {"height", "H", "image height, 1..256 (default 160)"},
                     {"colour", "C", "point colour added per cross pixel, 0..255 (default 34)"}},
                    &code);
  if (!args) return code;
  if (!args->has("points")) return fail(op.name, "--points is required (see --help)");
  if (!positional(op.name, *args, 1, "OUT")) return 2;
  std::string error;
  std::int64_t x0, x1, y0, y1, z0, z1, f0, f1;
  if (!parse_range(*args, "cr-x", -12500, 12500, &x0, &x1, &error) ||
      !parse_range(*args, "cr-y", 3000, 14000, &y0, &y1, &error) ||
      !parse_range(*args, "cr-z", -1700, 2300, &z0, &z1, &error) ||
      !parse_range(*args, "fov", 27000, 9000, &f0, &f1, &error))
    return fail(op.name, error);
  if (x1 <= x0 || y1 < y0 || z1 <= z0) return fail(op.name, "the critical region is empty (MIN must be below MAX)");
  if (f0 < 0 || f0 > 36000 || f1 < 0 || f1 > 36000) return fail(op.name, "--fov: angles must be in 0..36000");
  const auto width = args->get_int("width", 160, 1, static_cast<std::int64_t>(kMaxImageWidth), &error);
  const auto height = width ? args->get_int("height", 160, 1, static_cast<std::int64_t>(kMaxImageHeight), &error) : std::nullopt;
  const auto colour = height ? args->get_int("colour", 34, 0, 255, &error) : std::nullopt;
  const auto frame_opt = colour ? args->get_int("frame", -1, 0, 1LL << 40, &error) : std::nullopt;
  if (!frame_opt) return fail(op.name, error);

  const std::string path = args->get("points");
  std::ifstream csv(path);
  if (!csv) return fail(op.name, path + ": cannot open");
  static const char* kHeader = "frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return";
  std::string line;
  if (!std::getline(csv, line)) return fail(op.name, path + ": empty file (no CSV header)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kHeader) return fail(op.name, path + ": line 1: expected the header " + kHeader);

  std::int64_t frame = *frame_opt;
  std::vector<Point> points;
  std::size_t rows = 0, in_frame = 0, lineno = 1;
  while (std::getline(csv, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.push_back("");
    const std::string where = path + ": line " + std::to_string(lineno) + ": ";
    if (f.size() != 9) return fail(op.name, where + "expected 9 fields, found " + std::to_string(f.size()));
    static const char* kNames[] = {"frame", "laser", "azimuth_cdeg", "distance_mm", "x_mm", "y_mm", "z_mm", "reflectivity"};
    std::int64_t v[8];
    for (int k = 0; k < 8; ++k)
      if (!parse_int_field(f[static_cast<std::size_t>(k)], &v[k]))
        return fail(op.name, where + "bad " + kNames[k] + " '" + f[static_cast<std::size_t>(k)] + "'");
    if (v[2] < 0 || v[2] >= 36000) return fail(op.name, where + "azimuth_cdeg " + f[2] + " outside 0..35999");
    for (int k = 4; k <= 6; ++k)
      if (v[k] < -1000000 || v[k] > 1000000) return fail(op.name, where + kNames[k] + " " + f[static_cast<std::size_t>(k)] + " out of range");
    ++rows;
    if (frame < 0) frame = v[0];
    if (v[0] != frame) continue;
    ++in_frame;
    const std::int64_t az = v[2];
    const bool in_fov = f0 <= f1 ? (az >= f0 && az < f1) : (az >= f0 || az < f1);
    if (!in_fov || v[5] < y0 || v[5] > y1) continue;  // x and z: the map's business
    Point p;
    p.x_mm = static_cast<std::int32_t>(v[4]);
    p.y_mm = static_cast<std::int32_t>(v[5]);
    p.z_mm = static_cast<std::int32_t>(v[6]);
    points.push_back(p);
  }
  if (rows == 0) return fail(op.name, path + ": no data rows");
  if (in_frame == 0) return fail(op.name, path + ": no rows of frame " + std::to_string(frame));

  const RasterMap map{static_cast<std::int32_t>(x0), static_cast<std::int32_t>(x1), static_cast<std::int32_t>(z0),
                      static_cast<std::int32_t>(z1), static_cast<std::uint16_t>(*width), static_cast<std::uint16_t>(*height)};
  PgmImage out(static_cast<int>(*width), static_cast<int>(*height));
  RasterStats stats;
  const Status st = raster_points(Span<const Point>(points.data(), points.size()), map,
                                  static_cast<std::uint8_t>(*colour), out.view(), &stats);
  if (!st) return fail(op.name, st.reason(), 1);
  const int saved = save(op.name, args->positional()[0], out);
  if (saved != 0) return saved;
  const nlohmann::json summary = {{"frame", frame},      {"rows", rows},          {"frame_rows", in_frame},
                                  {"drawn", stats.drawn}, {"width", *width},      {"height", *height}};
  std::printf("%s\n", summary.dump().c_str());
  return 0;
}

constexpr Op kOps[] = {
    {"gaussian", run_gaussian, "IN OUT", "OUT = GaussianBlur(IN, Size(11, 11), 0), bit-exact to OpenCV on 8-bit images."},
    {"absdiff", run_absdiff, "A B OUT", "OUT = absdiff(A, B) (A and B the same size)."},
    {"threshold", run_threshold, "--t T IN OUT", "OUT = threshold(IN, T, 255, THRESH_BINARY): 255 where IN > T, else 0."},
    {"dilate", run_dilate, "--n N IN OUT",
     "OUT = dilate(IN, Mat(), Point(-1,-1), N): the (2N+1) x (2N+1) square; pixels outside never count."},
    {"contours", run_contours, "IN",
     "External contours of IN (nonzero = foreground), as findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) +\n"
     "boundingRect + contourArea, in OpenCV's order, as JSON on stdout:\n"
     "{\"width\":W,\"height\":H,\"components\":[{\"box\":[x,y,w,h],\"pixels\":n,\"area\":a,\"area_x2\":2a}],\"overflow\":0}"},
    {"raster", run_raster, "--points CSV [options] OUT",
     "Draws one frame of decoded points as the detector sees it: each point inside the critical region and\n"
     "field of view adds its colour to a 5-pixel cross (saturating at 255). Prints a JSON summary."},
};

const Op& op_named(const char* name) {
  for (const Op& op : kOps)
    if (!std::strcmp(op.name, name)) return op;
  return kOps[0];
}

void print_ops(std::FILE* out) {
  std::fprintf(out,
               "usage: lxguard image OP [options] FILES    (lxguard image OP --help for each)\n\n"
               "Image kernels on binary 8-bit PGM files (P5, maxval 255, at most %zux%zu), bit-exact to OpenCV.\n\n"
               "operations:\n",
               kMaxImageWidth, kMaxImageHeight);
  for (const Op& op : kOps) std::fprintf(out, "  %-10s %s\n", op.name, op.synopsis);
}

}  // namespace

int cmd_image(int argc, char** argv) {
  if (argc < 2) {
    print_ops(stderr);
    return 2;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    print_ops(stdout);
    return 0;
  }
  for (const Op& op : kOps) {
    if (std::strcmp(argv[1], op.name)) continue;
    // The operation sees itself as "image OP" in its messages and usage.
    std::string name = std::string("image ") + op.name;
    std::vector<char*> sub;
    sub.push_back(name.data());
    for (int i = 2; i < argc; ++i) sub.push_back(argv[i]);
    return op.run(static_cast<int>(sub.size()), sub.data());
  }
  std::fprintf(stderr, "lxguard image: unknown operation '%s' (see lxguard image --help)\n", argv[1]);
  return 2;
}

}  // namespace lxg::cli
