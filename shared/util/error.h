// Error types shared by every layer (STYLE.md, "one error policy"):
// bad input, configuration or I/O throws one of these; an expected failure
// (no pose, too few cells) is a result with a reason; a broken invariant aborts.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace bimodal {

// Input that cannot be accepted: names the file, the line (1-based; 0 when the
// input has no lines, e.g. a binary map, where `field` then carries the offset)
// and the field, so a user can find and fix it.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int64_t line, std::string field, std::string message);

  const std::string& file() const { return file_; }
  int64_t line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int64_t line_;
  std::string field_;
  std::string message_;
};

// The 1-based line of byte `byte` of `text` (the last line past its end),
// for an InputError found by offset.
int64_t LineOfByte(std::string_view text, size_t byte);

// A file that cannot be opened, read, written or renamed.
class IoError : public std::runtime_error {
 public:
  IoError(std::string path, const std::string& message);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Options or command-line values that are out of range (raised by Options::Check()).
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A command line that is well-formed but incomplete (e.g. none of the outputs
// a subcommand needs); commands exit with kExitUsage.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Throws ConfigError(message) unless `condition` holds.
void CheckOption(bool condition, const std::string& message);

}  // namespace bimodal
