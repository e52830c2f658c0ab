#include "tests/helpers/temp_dir.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "shared/util/file.h"

namespace bimodal::testing {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info == nullptr ? "none" : info->name();
  path_ = ::testing::TempDir() + "bimodal_" + std::to_string(getpid()) + "_" +
          std::to_string(counter++) + "_" + name;
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void WriteTextFile(const std::string& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary);
  out << contents;
  if (!out) throw std::runtime_error("cannot write test file " + path);
}

void WriteJpegClaimingSize(const std::string& jpeg_path, int width, int height,
                           const std::string& out_path) {
  std::string bytes = ReadFileToString(jpeg_path);
  const size_t sof = bytes.find("\xFF\xC0");
  if (sof == std::string::npos || sof + 9 > bytes.size()) {
    throw std::runtime_error("no SOF0 header in " + jpeg_path);
  }
  bytes[sof + 5] = static_cast<char>(height >> 8);
  bytes[sof + 6] = static_cast<char>(height & 0xFF);
  bytes[sof + 7] = static_cast<char>(width >> 8);
  bytes[sof + 8] = static_cast<char>(width & 0xFF);
  WriteTextFile(out_path, bytes);
}

}  // namespace bimodal::testing
