// What every pipeline-driving subcommand (run, eval, render, calibrate, explore) sets up the
// same way: the config (file or defaults), a configured Pipeline (one static instance: it holds
// several MB of buffers), and the golden background from a file when one is given.
#pragma once

#include <optional>
#include <string>

#include "lxguard/site/config.h"
#include "lxguard/app/pipeline.h"

namespace lxg::tools {

class RunSetup {
 public:
  // config_path "" = the defaults; background_path "" = take it from the input. A config
  // override may be applied to the loaded config before the pipeline is configured.
  static std::optional<RunSetup> create(const std::string& config_path,
                                        const std::string& background_path, std::string* error,
                                        void (*override_config)(Config*) = nullptr);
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
bool load_background(const std::string& path, Pipeline* pipeline, std::string* error,
                     CalibrationFileInfo* info = nullptr);

}  // namespace lxg::tools
