// What every fuzz target shares (issue 12). The contract under test: a reader
// either accepts its input or refuses it with InputError or IoError, which the
// commands report with exit code 3 or 4. Anything else is a finding: another
// exception (it escapes the target, std::terminate aborts and libFuzzer saves
// the input), a crash, a sanitizer report, a hang or a runaway allocation.
// fuzz_support.cc also defines every target's LLVMFuzzerInitialize: it
// silences the project's log, so that warnings about accepted input do not
// slow the fuzzer down.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "shared/util/error.h"

namespace bimodal::fuzz {

// Runs `read`: true when it accepted the input, false when it refused it.
template <typename Read>
bool AcceptOrRefuse(Read&& read) {
  try {
    read();
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const IoError&) {
    return false;
  }
}

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// This process's own scratch folder (created on first use, in the system's
// temporary folder), for readers that take a path.
const std::string& ScratchFolder();
// Writes `bytes` to <ScratchFolder()>/<name> (replacing it) and returns the path.
std::string ScratchFile(const std::string& name, std::string_view bytes);

// The project's binary files (map, fingerprint) end in a trailer "CRC3" and
// the little-endian CRC-32 of everything before it. A fuzzer cannot mend a
// checksum, so its targets take the body alone and append the right trailer:
// mutations then reach the parser instead of stopping at the checksum, which
// the unit tests check (a flipped byte is refused).
std::string WithChecksumTrailer(std::string_view body);
// The body of a file with such a trailer (for seeds), or all of it when it has none.
std::string_view WithoutChecksumTrailer(std::string_view file);

// Aborts with `what` on stderr: an invariant of an accepted input is broken
// (e.g. a map that does not survive its own round trip).
[[noreturn]] void Fail(const std::string& what);

}  // namespace bimodal::fuzz
