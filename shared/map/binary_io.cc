#include "shared/map/binary_io.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "shared/util/error.h"
#include "shared/util/file.h"

namespace bimodal {
namespace {

static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4,
              "the map file stores IEEE-754 binary32 floats");
static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8,
              "the map file stores IEEE-754 binary64 doubles");

template <typename Unsigned>
void AppendLittleEndian(Unsigned value, std::string& bytes) {
  for (size_t i = 0; i < sizeof(Unsigned); ++i) {
    bytes.push_back(static_cast<char>(static_cast<uint8_t>(value >> (8 * i))));
  }
}

template <typename Unsigned>
Unsigned DecodeLittleEndian(const unsigned char* data) {
  Unsigned value = 0;
  for (size_t i = 0; i < sizeof(Unsigned); ++i) {
    value = static_cast<Unsigned>(value | (static_cast<Unsigned>(data[i]) << (8 * i)));
  }
  return value;
}

constexpr uint64_t kFileChunkBytes = uint64_t{1} << 20;

}  // namespace

const unsigned char* MemoryByteSource::Get(uint64_t offset, uint64_t size) {
  if (offset < base_offset_ || size > this->size() - offset) {
    throw std::out_of_range("MemoryByteSource: bytes outside the buffer");
  }
  return reinterpret_cast<const unsigned char*>(bytes_.data()) + (offset - base_offset_);
}

uint32_t MemoryByteSource::Crc32(uint64_t offset, uint64_t size) {
  const unsigned char* data = Get(offset, size);
  return bimodal::Crc32({reinterpret_cast<const char*>(data), static_cast<size_t>(size)});
}

FileByteSource::FileByteSource(std::string path)
    : path_(std::move(path)), in_(OpenInputFile(path_)) {
  in_.seekg(0, std::ios::end);
  const std::streamoff end = in_.tellg();
  if (!in_ || end < 0) throw IoError(path_, "cannot seek: not a regular file");
  size_ = static_cast<uint64_t>(end);
}

void FileByteSource::Read(char* data, uint64_t size, uint64_t offset) {
  in_.read(data, static_cast<std::streamsize>(size));
  if (static_cast<uint64_t>(in_.gcount()) != size) {
    throw IoError(path_, "read failed at byte " + std::to_string(offset) +
                             ": the file is unreadable or shrank while read");
  }
}

void FileByteSource::Fill(uint64_t offset, uint64_t size) {
  if (!no_buffer_ && offset >= buffer_begin_ && offset <= buffer_begin_ + buffer_.size()) {
    buffer_.erase(0, static_cast<size_t>(offset - buffer_begin_));  // keep what is still ahead
  } else {
    buffer_.clear();
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    if (!in_) throw IoError(path_, "cannot seek to byte " + std::to_string(offset));
  }
  buffer_begin_ = offset;
  no_buffer_ = false;
  const size_t held = buffer_.size();
  const auto wanted =
      static_cast<size_t>(std::min(std::max(size, kFileChunkBytes), size_ - offset));
  if (wanted <= held) return;
  buffer_.resize(wanted);
  Read(buffer_.data() + held, wanted - held, offset + held);
}

const unsigned char* FileByteSource::Get(uint64_t offset, uint64_t size) {
  if (offset > size_ || size > size_ - offset) {
    throw std::out_of_range("FileByteSource: bytes outside " + path_);
  }
  if (no_buffer_ || offset < buffer_begin_ || offset + size > buffer_begin_ + buffer_.size()) {
    Fill(offset, size);
  }
  return reinterpret_cast<const unsigned char*>(buffer_.data()) + (offset - buffer_begin_);
}

uint32_t FileByteSource::Crc32(uint64_t offset, uint64_t size) {
  if (offset > size_ || size > size_ - offset) {
    throw std::out_of_range("FileByteSource: bytes outside " + path_);
  }
  buffer_.clear();
  no_buffer_ = true;  // the stream moves: the next Get seeks
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(offset));
  if (!in_) throw IoError(path_, "cannot seek to byte " + std::to_string(offset));
  std::string chunk(static_cast<size_t>(std::min(size, kFileChunkBytes)), '\0');
  uint32_t crc = 0;
  for (uint64_t done = 0; done < size;) {
    const auto step = static_cast<size_t>(std::min<uint64_t>(chunk.size(), size - done));
    Read(chunk.data(), step, offset + done);
    crc = bimodal::Crc32(std::string_view(chunk.data(), step), crc);
    done += step;
  }
  return crc;
}

void ByteWriter::U16(uint16_t value) { AppendLittleEndian(value, bytes_); }
void ByteWriter::U32(uint32_t value) { AppendLittleEndian(value, bytes_); }
void ByteWriter::U64(uint64_t value) { AppendLittleEndian(value, bytes_); }
void ByteWriter::I32(int32_t value) { U32(static_cast<uint32_t>(value)); }

void ByteWriter::F32(float value) {
  uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  U32(bits);
}

void ByteWriter::F64(double value) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  U64(bits);
}

void ByteWriter::Count(size_t count) {
  if (count > std::numeric_limits<uint32_t>::max()) {
    throw std::length_error("map file: count " + std::to_string(count) +
                            " does not fit the format's uint32");
  }
  U32(static_cast<uint32_t>(count));
}

void ByteWriter::Bytes(const uint8_t* data, size_t size) {
  if (size > 0) bytes_.append(reinterpret_cast<const char*>(data), size);
}

void ByteWriter::String(std::string_view text) {
  Count(text.size());
  Bytes(text);
}

ByteReader::ByteReader(std::string_view bytes, uint64_t base_offset, std::string origin_name,
                       std::string location)
    : ByteReader(std::make_shared<MemoryByteSource>(bytes, base_offset), base_offset, bytes.size(),
                 std::move(origin_name), std::move(location)) {}

ByteReader::ByteReader(std::shared_ptr<ByteSource> source, uint64_t begin, uint64_t size,
                       std::string origin_name, std::string location)
    : source_(std::move(source)),
      begin_(begin),
      size_(size),
      origin_name_(std::move(origin_name)),
      location_(std::move(location)) {
  if (begin > source_->size() || size > source_->size() - begin) {
    throw std::out_of_range("ByteReader: window outside its source");
  }
}

void ByteReader::Fail(const char* field, const std::string& message) const {
  FailAt(begin_ + last_start_, field, message);
}

void ByteReader::FailAt(uint64_t offset, const char* field, const std::string& message) const {
  std::string name = location_ + " @ offset " + std::to_string(offset) + ": ";
  if (record_kind_ != nullptr) {
    name += std::string(record_kind_) + "[" + std::to_string(record_index_) + "].";
  }
  throw InputError(origin_name_, 0, name + field, message);
}

uint64_t ByteReader::Advance(uint64_t size, const char* field) {
  last_start_ = position_;
  if (size > remaining()) {
    Fail(field, "truncated: needs " + std::to_string(size) + " bytes, only " +
                    std::to_string(remaining()) + " left");
  }
  position_ += size;
  return last_start_;
}

const unsigned char* ByteReader::Take(uint64_t size, const char* field) {
  const uint64_t start = Advance(size, field);
  return source_->Get(begin_ + start, size);
}

ByteReader ByteReader::Window(uint64_t size, const char* field, std::string location) {
  const uint64_t start = Advance(size, field);
  return {source_, begin_ + start, size, origin_name_, std::move(location)};
}

uint8_t ByteReader::U8(const char* field) { return *Take(1, field); }
uint16_t ByteReader::U16(const char* field) { return DecodeLittleEndian<uint16_t>(Take(2, field)); }
uint32_t ByteReader::U32(const char* field) { return DecodeLittleEndian<uint32_t>(Take(4, field)); }
uint64_t ByteReader::U64(const char* field) { return DecodeLittleEndian<uint64_t>(Take(8, field)); }
int32_t ByteReader::I32(const char* field) { return static_cast<int32_t>(U32(field)); }

float ByteReader::F32(const char* field) {
  const uint32_t bits = U32(field);
  float value = 0.0f;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

double ByteReader::F64(const char* field) {
  const uint64_t bits = U64(field);
  double value = 0.0;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

bool ByteReader::Bool(const char* field) {
  const uint8_t value = U8(field);
  if (value > 1) Fail(field, "boolean must be 0 or 1, found " + std::to_string(value));
  return value == 1;
}

uint32_t ByteReader::Count(const char* field, size_t min_element_bytes) {
  const uint32_t count = U32(field);
  if (min_element_bytes > 0 && count > remaining() / min_element_bytes) {
    Fail(field, "truncated: " + std::to_string(count) + " entries need at least " +
                    std::to_string(static_cast<uint64_t>(count) * min_element_bytes) +
                    " bytes, only " + std::to_string(remaining()) + " left");
  }
  return count;
}

std::string_view ByteReader::Bytes(uint64_t size, const char* field) {
  const unsigned char* data = Take(size, field);
  return {reinterpret_cast<const char*>(data), static_cast<size_t>(size)};
}

std::string ByteReader::String(const char* field) {
  const uint32_t size = U32(field);
  return std::string(Bytes(size, field));
}

}  // namespace bimodal
