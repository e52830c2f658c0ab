// `localizer locate`: the complete localizer on the command line (issue 10).
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "localizer/inputs.h"
#include "localizer/locate.h"
#include "shared/camera/exif.h"

namespace bimodal {

struct LocateCommand {
  LocalizerInputOptions inputs;
  std::string image;
  std::string intrinsics_path;
  int64_t max_image_pixels = kDefaultMaxImagePixels;
  std::string model_path;
  std::string fingerprint_path;
  std::string duplicate_cells = "first";
  std::string radio_method;
  std::string output;
  std::string png;
  std::string truth_path;
  VisionOptions vision;
  LocateOptions options;
};

void AddLocateCommand(CLI::App& app, LocateCommand& c);
int RunLocate(LocateCommand& c);

}  // namespace bimodal
