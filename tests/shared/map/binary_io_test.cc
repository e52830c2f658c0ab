#include "shared/map/binary_io.h"

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "tests/helpers/random.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

using ::testing::HasSubstr;

std::string RandomText(Random& random, size_t size) {
  std::string bytes(size, '\0');
  for (char& byte : bytes) byte = static_cast<char>(random.NextU64());
  return bytes;
}

constexpr uint64_t kMiB = uint64_t{1} << 20;

// Every range the map reader asks for, in order and out of it, comes back
// as the bytes in memory: small reads across the buffer's megabyte
// boundaries, one read larger than the buffer, a jump back and one ahead.
TEST(FileByteSourceTest, GivesEveryRangeAsTheBytesInMemory) {
  Random random = testing::TestRandom();
  testing::TempDir dir;
  const std::string bytes = RandomText(random, 3 * kMiB + 12345);
  testing::WriteTextFile(dir.File("data.bin"), bytes);
  FileByteSource file(dir.File("data.bin"));
  ASSERT_EQ(file.size(), bytes.size());
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  for (uint64_t offset = 0; offset + 40 < 2 * kMiB + 100;) {
    const uint64_t size = 1 + random.NextU64() % 37;
    ranges.emplace_back(offset, size);
    offset += size;
  }
  ranges.emplace_back(kMiB - 3, 6);                 // back, across a boundary
  ranges.emplace_back(kMiB + 10, kMiB + kMiB / 2);  // larger than the buffer
  ranges.emplace_back(0, 0);                        // empty, at the start
  ranges.emplace_back(3 * kMiB, 12345);             // ahead, to the end
  ranges.emplace_back(bytes.size(), 0);             // empty, at the end
  for (const auto& [offset, size] : ranges) {
    const unsigned char* data = file.Get(offset, size);
    ASSERT_EQ(std::string(reinterpret_cast<const char*>(data), size), bytes.substr(offset, size))
        << "offset " << offset << ", size " << size;
  }
  EXPECT_EQ(file.Crc32(0, bytes.size()), Crc32(bytes));
  EXPECT_EQ(file.Crc32(kMiB - 1, kMiB + 2),
            Crc32(std::string_view(bytes).substr(kMiB - 1, kMiB + 2)));
  // After the checksum moved the stream, reads still seek to their bytes.
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(file.Get(17, 5)), 5), bytes.substr(17, 5));
}

TEST(FileByteSourceTest, RefusesWhatItCannotRead) {
  testing::TempDir dir;
  EXPECT_THROW(FileByteSource(dir.File("absent.bin")), IoError);
  try {
    FileByteSource source(dir.path());
    ADD_FAILURE() << "a directory was opened";
  } catch (const IoError& error) {
    EXPECT_THAT(error.what(), HasSubstr("is a directory"));
  }
  testing::WriteTextFile(dir.File("ten.bin"), "0123456789");
  FileByteSource ten(dir.File("ten.bin"));
  EXPECT_THROW(ten.Get(8, 3), std::out_of_range);
  EXPECT_THROW(ten.Crc32(11, 0), std::out_of_range);
  // A file cut short after it was opened: the read says so, never garbage.
  const std::string bytes(3 * kMiB, 'a');
  testing::WriteTextFile(dir.File("shrinks.bin"), bytes);
  FileByteSource shrinks(dir.File("shrinks.bin"));
  std::filesystem::resize_file(dir.File("shrinks.bin"), kMiB);
  try {
    shrinks.Get(2 * kMiB, 10);
    ADD_FAILURE() << "a read past the new end succeeded";
  } catch (const IoError& error) {
    EXPECT_THAT(error.what(), HasSubstr("shrank"));
  }
}

// A window reads its own bytes, names its location and absolute offsets in
// errors, and is skipped in the reader it came from.
TEST(ByteReaderTest, AWindowReadsItsBytesAndIsSkippedInItsParent) {
  testing::TempDir dir;
  ByteWriter out;
  out.U32(7);
  out.U32(0xabcdef01u);
  out.U16(513);
  out.U32(9);
  testing::WriteTextFile(dir.File("w.bin"), out.bytes());
  auto source = std::make_shared<FileByteSource>(dir.File("w.bin"));
  ByteReader file(source, 0, source->size(), "w.bin", "header");
  EXPECT_EQ(file.U32("count"), 7u);
  ByteReader window = file.Window(6, "payload", "section TEST v1");
  EXPECT_EQ(file.offset(), 10u);
  EXPECT_EQ(file.U32("after"), 9u);  // the parent reads on, past the window
  EXPECT_EQ(window.U32("first"), 0xabcdef01u);
  EXPECT_EQ(window.remaining(), 2u);
  try {
    window.U32("second");
    ADD_FAILURE() << "read past the window";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "w.bin");
    EXPECT_EQ(error.field(), "section TEST v1 @ offset 8: second");
    EXPECT_THAT(error.message(), HasSubstr("needs 4 bytes, only 2 left"));
  }
  EXPECT_THROW(file.Window(1, "payload", "beyond"), InputError);
  // A reader from memory and one from the file read the same.
  ByteReader memory(out.bytes(), 0, "w.bin", "header");
  EXPECT_EQ(memory.U32("count"), 7u);
  EXPECT_EQ(memory.Window(6, "payload", "x").U16("u16"), 0xef01u);
  EXPECT_EQ(memory.U32("after"), 9u);
}

}  // namespace
}  // namespace bimodal
