#include "shared/util/error.h"

#include <algorithm>
#include <utility>

namespace bimodal {
namespace {

std::string FormatInputError(const std::string& file, int64_t line, const std::string& field,
                             const std::string& message) {
  std::string text = file.empty() ? std::string("<input>") : file;
  if (line > 0) text += ":" + std::to_string(line);
  text += ": ";
  if (!field.empty()) text += "field '" + field + "': ";
  return text + message;
}

}  // namespace

InputError::InputError(std::string file, int64_t line, std::string field, std::string message)
    : std::runtime_error(FormatInputError(file, line, field, message)),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)),
      message_(std::move(message)) {}

IoError::IoError(std::string path, const std::string& message)
    : std::runtime_error(path + ": " + message), path_(std::move(path)) {}

int64_t LineOfByte(std::string_view text, size_t byte) {
  const size_t end = std::min(byte, text.size());
  return 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n');
}

void CheckOption(bool condition, const std::string& message) {
  if (!condition) throw ConfigError(message);
}

}  // namespace bimodal
