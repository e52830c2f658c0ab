#include "shared/util/file.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "shared/util/error.h"

namespace bimodal {
namespace fs = std::filesystem;
namespace {

std::string ErrnoText() { return std::strerror(errno); }

// A unique sibling of `path`, so the rename stays within one file system.
std::string TemporarySibling(const std::string& path) {
  static int counter = 0;
  return path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
}

void SyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

void RenameIntoPlace(const std::string& temporary, const std::string& path) {
  SyncFile(temporary);
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    fs::remove(temporary, error);
    throw IoError(path, "cannot rename temporary file into place: " + error.message());
  }
}

}  // namespace

std::ifstream OpenInputFile(const std::string& path) {
  std::error_code error;
  if (fs::is_directory(path, error)) throw IoError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open for reading: " + ErrnoText());
  return in;
}

std::string ReadFileToString(const std::string& path) {
  std::ifstream in = OpenInputFile(path);
  std::error_code error;
  if (fs::is_regular_file(path, error)) {
    // One read of the known size: several times faster than streaming the
    // buffer into a growing string, and no spare capacity.
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (in && size >= 0) {
      std::string bytes(static_cast<size_t>(size), '\0');
      in.read(bytes.data(), size);
      if (in.gcount() != size) throw IoError(path, "read failed: the file shrank while read");
      if (in.peek() == std::ifstream::traits_type::eof()) return bytes;
      // The file grew while read: the rest is streamed below.
      in.clear();
      std::ostringstream rest;
      rest << in.rdbuf();
      return bytes + std::move(rest).str();
    }
    in.clear();
    in.seekg(0, std::ios::beg);
  }
  std::ostringstream buffer;  // a pipe or a device: streamed
  buffer << in.rdbuf();
  if (in.bad()) throw IoError(path, "read failed: " + ErrnoText());
  return std::move(buffer).str();
}

void CheckOutputFolder(const std::string& path) {
  fs::path folder = fs::path(path).parent_path();
  if (folder.empty()) folder = ".";
  std::error_code error;
  if (!fs::is_directory(folder, error)) {
    throw IoError(path, "output folder '" + folder.string() + "' does not exist");
  }
  if (fs::is_directory(path, error)) throw IoError(path, "output path is a directory");
}

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  WriteStreamAtomically(path, [&](std::ostream& out) {
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  });
}

void WriteStreamAtomically(const std::string& path,
                           const std::function<void(std::ostream& out)>& write) {
  WriteFileAtomicallyWith(path, [&](const std::string& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(temporary, "cannot open for writing: " + ErrnoText());
    write(out);
    out.flush();
    if (!out) throw IoError(temporary, "write failed: " + ErrnoText());
  });
}

void WriteFileAtomicallyWith(const std::string& path,
                             const std::function<void(const std::string&)>& write) {
  CheckOutputFolder(path);
  const std::string temporary = TemporarySibling(path);
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code error;
  if (!fs::is_regular_file(temporary, error)) {
    throw IoError(path, "writer produced no file");
  }
  RenameIntoPlace(temporary, path);
}

uint32_t Crc32(std::string_view bytes, uint32_t crc) {
  uLong value = crc;
  const auto* data = reinterpret_cast<const Bytef*>(bytes.data());
  size_t remaining = bytes.size();
  while (remaining > 0) {  // zlib takes uInt lengths
    const uInt chunk = remaining > (1u << 30) ? (1u << 30) : static_cast<uInt>(remaining);
    value = crc32(value, data, chunk);
    data += chunk;
    remaining -= chunk;
  }
  return static_cast<uint32_t>(value);
}

uint32_t Crc32OfFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open for reading: " + ErrnoText());
  std::string buffer(1 << 16, '\0');
  uint32_t crc = 0;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    crc = Crc32(std::string_view(buffer.data(), static_cast<size_t>(in.gcount())), crc);
  }
  if (in.bad()) throw IoError(path, "read failed: " + ErrnoText());
  return crc;
}

}  // namespace bimodal
