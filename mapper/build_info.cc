#include "mapper/build_info.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/numbers.h"
#include "shared/util/version.h"

namespace bimodal {
namespace fs = std::filesystem;

std::vector<InputRecord> DescribeInput(const std::string& path) {
  std::vector<std::string> files;
  std::error_code error;
  if (fs::is_directory(path, error)) {
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file()) files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
  } else {
    files.push_back(path);
  }
  std::vector<InputRecord> records;
  for (const std::string& file : files) {
    const auto size = fs::file_size(file, error);
    if (error) throw IoError(file, "cannot read size: " + error.message());
    records.push_back({file, static_cast<uint64_t>(size), Crc32OfFile(file)});
  }
  return records;
}

BuildInfo NewBuildInfo() {
  BuildInfo build;
  build.project_version = kProjectVersion;
  return build;
}

double RecordRegistrationRms(const std::vector<double>& residuals, BuildInfo* build) {
  if (residuals.empty()) throw std::logic_error("registration rms of no residuals");
  double sum = 0.0;
  for (const double residual : residuals) sum += residual * residual;
  const double rms = std::sqrt(sum / static_cast<double>(residuals.size()));
  build->parameters[kRegistrationRmsParameter] = FormatShortest(rms);
  return rms;
}

}  // namespace bimodal
