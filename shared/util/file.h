// File helpers with the project's guarantees: outputs are written to a
// temporary file in the same folder and renamed into place, so a failed run
// never leaves a half-written file and never destroys the previous one.
#pragma once

#include <cstdint>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace bimodal {

// Opens a file for binary reading; throws IoError naming the path when it is
// a directory or cannot be opened.
std::ifstream OpenInputFile(const std::string& path);
// Reads a whole file; throws IoError naming the path when it cannot.
std::string ReadFileToString(const std::string& path);

// Writes `contents` to `path` atomically (temporary file, flush, fsync, rename).
// Throws IoError and leaves any existing `path` untouched on failure.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// The same for contents written as they are made (results of a long run,
// not held in memory): `write(out)` writes to a temporary file, renamed onto
// `path` when it returns; if it throws, `path` is kept.
void WriteStreamAtomically(const std::string& path,
                           const std::function<void(std::ostream& out)>& write);

// Calls `write(temporary_path)` to let a library (e.g. PCL) write a file by
// name, then renames the temporary file onto `path`. If `write` throws or the
// file is missing afterwards, the temporary file is removed and `path` is kept.
void WriteFileAtomicallyWith(const std::string& path,
                             const std::function<void(const std::string& temporary_path)>& write);

// Throws IoError unless the folder that `path` would be written into exists
// and is a directory; lets commands fail before long work, not after.
void CheckOutputFolder(const std::string& path);

// CRC-32 (zlib, ISO-HDLC polynomial) of a buffer, chained through `crc`.
uint32_t Crc32(std::string_view bytes, uint32_t crc = 0);
// CRC-32 of a file's contents, streamed; throws IoError when unreadable.
uint32_t Crc32OfFile(const std::string& path);

}  // namespace bimodal
