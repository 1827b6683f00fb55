#include "tools/lib/run_setup.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "tools/lib/config_json.h"
#include "tools/lib/ipv4_addr.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/pgm.h"

namespace lxg::tools {
namespace {
Pipeline g_pipeline;  // static: several MB, like on the board

// ReplayedCapture's rule. Two or more sources (or none) leave the config as it is: the strict
// filter then says what it dropped.
bool adopt_single_source(const ReplayedCapture& capture, Config* c, std::string* error) {
  std::vector<std::uint32_t> sources;
  if (!capture_lidar_sources(capture.path, c->lidar.data_port, 2, &sources, error)) return false;
  if (sources.size() != 1 || sources[0] == c->lidar.source_ip || c->lidar.source_ip == 0) return true;
  c->lidar.source_ip = sources[0];
  std::fprintf(stderr, "%s: %s: lidar.source_ip not set; taking the capture's one lidar source %s\n",
               capture.tool, capture.path.c_str(), format_ipv4(sources[0]).c_str());
  return true;
}
}  // namespace

bool capture_lidar_sources(const std::string& path, std::uint16_t data_port, std::size_t limit,
                           std::vector<std::uint32_t>* sources, std::string* error) {
  CaptureFile file;
  if (!file.open(path, error)) return false;
  NetConfig any;  // every source, the data port only
  any.source_ip = 0;
  any.data_port = data_port;
  any.position_port = data_port;
  UdpDatagram d;
  while (sources->size() < limit && file.next_datagram(any, &d)) {
    if (std::find(sources->begin(), sources->end(), d.source_ip) == sources->end())
      sources->push_back(d.source_ip);
  }
  return true;  // a badly ended file is the replay's to report
}

std::optional<RunSetup> RunSetup::create(const std::string& config_path,
                                         const std::string& background_path, std::string* error,
                                         void (*override_config)(Config*),
                                         const ReplayedCapture* capture) {
  Config config;
  bool sets_source_ip = false;
  if (!config_path.empty() && !load_config_file(config_path, &config, error, &sets_source_ip))
    return std::nullopt;
  if (override_config) override_config(&config);
  if (capture && capture->raw_record_bytes == 0 && !sets_source_ip &&
      !adopt_single_source(*capture, &config, error))
    return std::nullopt;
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
