// A fresh folder per test, removed when the test ends.
#pragma once

#include <string>

namespace bimodal::testing {

class TempDir {
 public:
  TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir();

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes `contents` to `path` (plain, not atomic: test fixtures only).
void WriteTextFile(const std::string& path, const std::string& contents);

// Copies the JPEG at `jpeg_path` to `out_path` with the size in its SOF0
// header replaced by width x height, as a hostile or broken file would claim
// it (the compressed data stays that of the original size).
void WriteJpegClaimingSize(const std::string& jpeg_path, int width, int height,
                           const std::string& out_path);

}  // namespace bimodal::testing
