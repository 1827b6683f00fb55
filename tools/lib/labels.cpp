#include "tools/lib/labels.h"

#include <fstream>
#include <nlohmann/json.hpp>

namespace lxg::tools {

bool read_labels(const std::string& path, std::vector<LabelFrame>* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  out->clear();
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      LabelFrame f;
      f.frame = j.at("frame").get<std::uint32_t>();
      f.t_us = j.at("t_us").get<std::uint32_t>();
      for (const auto& t : j.at("targets")) {
        LabelTarget lt;
        lt.id = t.at("id").get<std::uint32_t>();
        lt.cls = t.at("class").get<std::string>();
        lt.bbox_mm = t.at("bbox_mm").get<std::array<std::int32_t, 6>>();
        lt.points = t.value("points", 0u);
        if (t.contains("velocity_mm_s")) lt.velocity_mm_s = t["velocity_mm_s"].get<std::array<std::int32_t, 3>>();
        f.targets.push_back(std::move(lt));
      }
      out->push_back(std::move(f));
    } catch (const std::exception& e) {
      *error = path + ":" + std::to_string(n) + ": not a labels line (" + e.what() + ")";
      return false;
    }
  }
  if (out->empty()) {
    *error = path + ": no labelled frames";
    return false;
  }
  return true;
}

}  // namespace lxg::tools
