// What every pipeline-driving subcommand (run, eval, render, calibrate, explore) sets up the
// same way: the config (file or defaults), a configured Pipeline (one static instance: it holds
// several MB of buffers), and the golden background from a file when one is given.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "lxguard/app/pipeline.h"

namespace lxg::tools {

// A capture the pipeline will replay. When its config leaves lidar.source_ip unset (no config
// file, or one without that field) and the capture's data-port datagrams all come from one
// source, that source is taken, and stderr says so ("<tool>: <path>: lidar.source_ip not set;
// taking the capture's one lidar source 192.168.1.200"): replaying a capture is the first thing
// a user does, and captures come from lidars at any address. A config that sets the field keeps
// the strict filter, and so does live input (and the node, which never guesses).
struct ReplayedCapture {
  std::string path;
  std::size_t raw_record_bytes = 0;  // raw payload files have no addresses: nothing to take
  const char* tool = "lxguard";     // names the message
};

class RunSetup {
 public:
  // config_path "" = the defaults; background_path "" = take it from the input. A config
  // override may be applied to the loaded config before the pipeline is configured; `capture`
  // (may be null) is the capture to be replayed (ReplayedCapture).
  static std::optional<RunSetup> create(const std::string& config_path,
                                        const std::string& background_path, std::string* error,
                                        void (*override_config)(Config*) = nullptr,
                                        const ReplayedCapture* capture = nullptr);
  // The same from a Config already loaded and validated (lxguard view applies edited ones);
  // errors name `config_name`.
  static std::optional<RunSetup> create_from(const Config& config, const std::string& config_name,
                                             const std::string& background_path, std::string* error);
  const Config& config() const { return config_; }
  Pipeline& pipeline() const { return *pipeline_; }

 private:
  Config config_;
  Pipeline* pipeline_ = nullptr;
};

// Loads a background file into a configured pipeline: a calibration file written by
// `lxguard calibrate` (calib_file.h: told by its magic, refused when made for another image,
// CR, FoV or pose, naming the field), or else a PGM of a raw raster the size of the configured
// image (the paper's golden frame, smoothed here). `info` (may be null) gets the calibration
// file's header.
// The distinct sources of the capture's datagrams to `data_port`, in order of appearance (at
// most `limit`); false with *error when the file cannot be read.
bool capture_lidar_sources(const std::string& path, std::uint16_t data_port, std::size_t limit,
                           std::vector<std::uint32_t>* sources, std::string* error);

bool load_background(const std::string& path, Pipeline* pipeline, std::string* error,
                     CalibrationFileInfo* info = nullptr);

}  // namespace lxg::tools
