// Little-endian byte encoding for the map file (shared/map/map_file.h).
//
// Integers are assembled and split with shifts, so the bytes are the same on
// any host whatever its endianness; floating-point values travel as their
// IEEE-754 bit patterns (bit-exact, NaN payloads and -0.0 included).
// The reader is bounds-checked: every read that would run past its window
// throws InputError naming the file, the location (e.g. "section LMKS v1"),
// the absolute byte offset and the field. It reads from a ByteSource: a
// buffer in memory, or a file read through a small buffer, so that a map is
// decoded without holding its bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

namespace bimodal {

class ByteWriter {
 public:
  void U8(uint8_t value) { bytes_.push_back(static_cast<char>(value)); }
  void U16(uint16_t value);
  void U32(uint32_t value);
  void U64(uint64_t value);
  void I32(int32_t value);
  void F32(float value);
  void F64(double value);
  void Bool(bool value) { U8(value ? 1 : 0); }
  // A count or length, as uint32; throws std::length_error beyond UINT32_MAX.
  void Count(size_t count);
  // Raw bytes, no length prefix.
  void Bytes(std::string_view bytes) { bytes_.append(bytes); }
  void Bytes(const uint8_t* data, size_t size);
  // uint32 length, then the bytes.
  void String(std::string_view text);

  size_t size() const { return bytes_.size(); }
  const std::string& bytes() const { return bytes_; }
  std::string Release() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

// Where a ByteReader's bytes come from, addressed by absolute offset.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Bytes [offset, offset + size), which must lie within size(); valid until
  // the next call. Reading in order is the cheap case.
  virtual const unsigned char* Get(uint64_t offset, uint64_t size) = 0;
  // CRC-32 (zlib) of bytes [offset, offset + size).
  virtual uint32_t Crc32(uint64_t offset, uint64_t size) = 0;
  virtual uint64_t size() const = 0;
};

// `bytes` held by the caller (not copied; they must outlive the source), as
// the bytes of a file from `base_offset` on.
class MemoryByteSource final : public ByteSource {
 public:
  explicit MemoryByteSource(std::string_view bytes, uint64_t base_offset = 0)
      : bytes_(bytes), base_offset_(base_offset) {}
  const unsigned char* Get(uint64_t offset, uint64_t size) override;
  uint32_t Crc32(uint64_t offset, uint64_t size) override;
  uint64_t size() const override { return base_offset_ + bytes_.size(); }

 private:
  std::string_view bytes_;
  uint64_t base_offset_;
};

// A regular file, read through a buffer that holds a megabyte or the largest
// single field asked for, whichever is more; going back seeks. Throws
// IoError naming the path when the file cannot be opened, is a directory or
// not seekable, or a read comes up short (the file shrank while read).
class FileByteSource final : public ByteSource {
 public:
  explicit FileByteSource(std::string path);
  const unsigned char* Get(uint64_t offset, uint64_t size) override;
  uint32_t Crc32(uint64_t offset, uint64_t size) override;
  uint64_t size() const override { return size_; }

 private:
  // Makes the buffer start at `offset` and hold at least `size` bytes.
  void Fill(uint64_t offset, uint64_t size);
  void Read(char* data, uint64_t size, uint64_t offset);

  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
  std::string buffer_;
  // The file offset of buffer_[0]; the stream stands at buffer_begin_ +
  // buffer_.size() unless no_buffer_ (after a seek elsewhere).
  uint64_t buffer_begin_ = 0;
  bool no_buffer_ = true;
};

class ByteReader {
 public:
  // Reads `bytes`, a window of the file `origin_name` that starts at
  // `base_offset`; `location` says which part of the file it is ("header",
  // "section KFRM v1") in error messages. The bytes are not copied.
  ByteReader(std::string_view bytes, uint64_t base_offset, std::string origin_name,
             std::string location);
  // Reads bytes [begin, begin + size) of `source`.
  ByteReader(std::shared_ptr<ByteSource> source, uint64_t begin, uint64_t size,
             std::string origin_name, std::string location);

  // Names the record being read, so errors say "landmarks[12].observations"
  // rather than just "observations". Cheap: no string is built until an error.
  void SetRecord(const char* kind, uint64_t index) {
    record_kind_ = kind;
    record_index_ = index;
  }
  void ClearRecord() { record_kind_ = nullptr; }

  uint8_t U8(const char* field);
  uint16_t U16(const char* field);
  uint32_t U32(const char* field);
  uint64_t U64(const char* field);
  int32_t I32(const char* field);
  float F32(const char* field);
  double F64(const char* field);
  // Exactly 0 or 1; anything else is corruption.
  bool Bool(const char* field);
  // A uint32 count of elements taking at least `min_element_bytes` each. A
  // count the remaining bytes cannot hold is refused before anyone allocates
  // for it, so a garbage count never drives a huge allocation.
  uint32_t Count(const char* field, size_t min_element_bytes);
  // `size` raw bytes: a view valid until the next read.
  std::string_view Bytes(uint64_t size, const char* field);
  // The next `size` bytes as a reader of their own, named `location` in
  // errors, and skipped in this one (nothing is read until the new reader is).
  ByteReader Window(uint64_t size, const char* field, std::string location);
  // uint32 length, then the bytes.
  std::string String(const char* field);

  // Absolute offset (in the file) of the next byte to read; bytes left.
  uint64_t offset() const { return begin_ + position_; }
  uint64_t remaining() const { return size_ - position_; }

  // Throws InputError for the field last read (or being read).
  [[noreturn]] void Fail(const char* field, const std::string& message) const;
  // The same for a field read earlier, at absolute offset `offset`.
  [[noreturn]] void FailAt(uint64_t offset, const char* field, const std::string& message) const;

 private:
  const unsigned char* Take(uint64_t size, const char* field);

  // Bounds-checks a read of `size` bytes and moves past them; returns where
  // they begin, relative to begin_.
  uint64_t Advance(uint64_t size, const char* field);

  std::shared_ptr<ByteSource> source_;
  uint64_t begin_;  // absolute offset of the window
  uint64_t size_;
  uint64_t position_ = 0;
  uint64_t last_start_ = 0;  // where the last read began, for error offsets
  std::string origin_name_;
  std::string location_;
  const char* record_kind_ = nullptr;
  uint64_t record_index_ = 0;
};

}  // namespace bimodal
