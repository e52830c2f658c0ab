// What every command's main() shares: the flags every command has, the exit
// codes in --help, and CLI11's parse errors mapped onto kExitUsage. Header
// only, and included only by main() files: command-line parsing stays in the
// executables (STYLE.md 4).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "shared/util/command.h"
#include "shared/util/error.h"
#include "shared/util/log.h"
#include "shared/util/progress.h"
#include "shared/util/version.h"

namespace bimodal {

inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 success, 1 internal error, 2 bad command line, 3 input file refused "
    "(file, line and field named), 4 file not readable or writable, 5 option out of range.";

struct CommonFlags {
  bool quiet = false;
  std::string log_level = "info";

  // Applies --quiet and --log-level; throws ConfigError for an unknown level.
  void Apply() const {
    SetLogLevel(quiet ? LogLevel::kWarning : ParseLogLevel(log_level));
    SetProgressEnabled(!quiet);
  }
};

// --version, -q/--quiet, --log-level and the exit codes in the footer. Call
// before adding subcommands: they inherit `fallthrough`, so the common flags
// work after the subcommand's name too (`mapper info -q x.map`).
inline void AddCommonFlags(CLI::App& app, const std::string& program, CommonFlags& flags) {
  app.footer(kExitCodesHelp);
  app.fallthrough();
  app.set_version_flag("--version", program + " " + kProjectVersion);
  app.add_flag("-q,--quiet", flags.quiet, "No progress bars; only warnings and errors on stderr");
  app.add_option("--log-level", flags.log_level, "debug, info, warning, error or silent")
      ->capture_default_str();
}

// --max-image-pixels for a command that reads photos or frames; `value`
// holds the default (kDefaultMaxImagePixels of shared/camera/exif.h). The
// command checks it with CheckMaxImagePixels (exit 5 when not positive).
inline void AddMaxImagePixelsOption(CLI::App& app, int64_t& value) {
  app.add_option("--max-image-pixels", value,
                 "Refuse images of more pixels than this, from their header, before decoding")
      ->capture_default_str();
}
inline void CheckMaxImagePixels(int64_t value) {
  CheckOption(value > 0, "--max-image-pixels must be positive");
}

// Parses; on --help/--version or a parse error returns the exit code to end
// with (0 or kExitUsage) after CLI11 printed its message, else nullopt.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? kExitSuccess : kExitUsage;
  }
  return std::nullopt;
}

}  // namespace bimodal
