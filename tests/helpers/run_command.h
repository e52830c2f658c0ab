// Runs one of the project's commands as a user would, for tests of exit codes
// and messages.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bimodal::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `<BinaryPath(command)> <arguments>` through the shell (arguments are
// passed as written: quote them if needed) and captures both streams.
CommandResult RunProjectCommand(const std::string& command, const std::string& arguments);

// Each line of `text` parsed as JSON (a command's JSON Lines output).
std::vector<nlohmann::json> ParseJsonLines(const std::string& text);

}  // namespace bimodal::testing
