#include "tools/lib/report_json.h"

#include <vector>

#include "lxguard/app/report_line.h"

namespace lxg::tools {

// The core writes it (lxguard/app/report_line.h), so the node's console prints the same bytes.
std::string frame_report_json(const FrameReport& r) {
  std::vector<char> buf(kFrameLineMaxBytes);
  JsonWriter w(buf.data(), buf.size());
  write_frame_report_json(r, &w);
  return std::string(w.c_str(), w.size());
}

}  // namespace lxg::tools
