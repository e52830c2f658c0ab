#include "localizer/command_options.h"

#include "shared/util/error.h"

namespace bimodal {

void AddDuplicateCellsOption(CLI::App& command, std::string& value) {
  command
      .add_option("--duplicate-cells", value,
                  "A cell listed twice in one report: 'first' keeps its first row (NMR logs "
                  "repeat the serving cell as a neighbour), 'strongest' the stronger, 'reject' "
                  "refuses the file")
      ->check(CLI::IsMember({"first", "strongest", "reject"}))
      ->capture_default_str();
}

void AddOccupancyOption(CLI::App& command, double& flat_share) {
  command
      .add_option("--occupancy-flat-share", flat_share,
                  "Fingerprint methods: the flat share (0 to 1] of the prior on where phones "
                  "are, the rest being where the fingerprint's training reports were taken "
                  "(1: a flat prior)")
      ->capture_default_str();
}

DuplicateCells ParseDuplicateCells(const std::string& value) {
  return value == "reject"      ? DuplicateCells::kReject
         : value == "strongest" ? DuplicateCells::kKeepStrongest
                                : DuplicateCells::kKeepFirst;
}

Shot LoadShotOfRecord(const ShotRecord& record, const std::string& shots_path,
                      const std::string& intrinsics_path, const Map& map,
                      int64_t max_image_pixels) {
  if (shots_path.empty()) {
    return LoadShot(record.image_path, intrinsics_path, map, max_image_pixels);
  }
  const std::string where = shots_path + ":" + std::to_string(record.line) + ", field 'image'";
  try {
    return LoadShot(record.image_path, intrinsics_path, map, max_image_pixels);
  } catch (const IoError& error) {
    throw IoError(where, error.what());
  } catch (const InputError& error) {
    throw InputError(shots_path, record.line, "image", error.what());
  }
}

}  // namespace bimodal
