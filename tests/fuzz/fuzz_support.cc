#include "tests/fuzz/fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "shared/util/file.h"
#include "shared/util/log.h"

namespace bimodal::fuzz {

namespace {

// Created on first use, removed at exit.
struct Scratch {
  Scratch()
      : path((std::filesystem::temp_directory_path() /
              ("bimodal-fuzz-" + std::to_string(::getpid())))
                 .string()) {
    std::filesystem::create_directories(path);
  }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::string path;
};

}  // namespace

const std::string& ScratchFolder() {
  static const Scratch scratch;
  return scratch.path;
}

std::string ScratchFile(const std::string& name, std::string_view bytes) {
  std::string path = ScratchFolder() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) Fail("cannot write the scratch file " + path);
  return path;
}

std::string WithChecksumTrailer(std::string_view body) {
  std::string file(body);
  file += "CRC3";
  const uint32_t crc = Crc32(body);
  for (int shift = 0; shift < 32; shift += 8) file += static_cast<char>((crc >> shift) & 0xFF);
  return file;
}

std::string_view WithoutChecksumTrailer(std::string_view file) {
  constexpr size_t kTrailerSize = 8;
  if (file.size() < kTrailerSize || file.substr(file.size() - kTrailerSize, 4) != "CRC3") {
    return file;
  }
  return file.substr(0, file.size() - kTrailerSize);
}

void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}

}  // namespace bimodal::fuzz

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  bimodal::SetLogLevel(bimodal::LogLevel::kSilent);
  return 0;
}
