#include "tools/lib/run_setup.h"

#include <fstream>
#include <iterator>
#include <vector>

#include "tools/lib/config_json.h"
#include "tools/lib/pgm.h"

namespace lxg::tools {
namespace {
Pipeline g_pipeline;  // static: several MB, like on the board
}  // namespace

std::optional<RunSetup> RunSetup::create(const std::string& config_path,
                                         const std::string& background_path, std::string* error,
                                         void (*override_config)(Config*)) {
  Config config;
  if (!config_path.empty() && !load_config_file(config_path, &config, error)) return std::nullopt;
  if (override_config) override_config(&config);
  return create_from(config, config_path.empty() ? std::string("config") : config_path, background_path, error);
}

std::optional<RunSetup> RunSetup::create_from(const Config& config, const std::string& config_name,
                                              const std::string& background_path, std::string* error) {
  RunSetup s;
  s.config_ = config;
  PipelineSettings settings;
  Status st = pipeline_settings(s.config_, &settings);
  if (st.is_ok()) st = g_pipeline.configure(settings);
  if (!st.is_ok()) {
    *error = config_name + ": " + st.reason();
    return std::nullopt;
  }
  s.pipeline_ = &g_pipeline;
  if (!background_path.empty() && !load_background(background_path, s.pipeline_, error))
    return std::nullopt;
  return s;
}

bool load_background(const std::string& path, Pipeline* pipeline, std::string* error,
                     CalibrationFileInfo* info) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = path + ": cannot open";
    return false;
  }
  // The largest calibration file is 192 KiB; anything much larger is some other file.
  constexpr std::size_t kMaxBytes = 4u << 20;
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.size() > kMaxBytes) {
    *error = path + ": larger than 4 MiB (not a calibration file or PGM)";
    return false;
  }
  Status st;
  if (is_calibration_file(ByteSpan(bytes.data(), bytes.size()))) {
    st = pipeline->load_calibration(ByteSpan(bytes.data(), bytes.size()), info);
  } else {
    PgmImage img;
    if (!parse_pgm(bytes, path, &img, error)) {
      *error += " (nor an lxguard calibration file)";
      return false;
    }
    st = pipeline->set_background_raw(img.view());
  }
  if (!st.is_ok()) {
    *error = path + ": " + st.reason();
    return false;
  }
  return true;
}

}  // namespace lxg::tools
