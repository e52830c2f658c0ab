#include "localizer/radio_training.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "shared/util/error.h"
#include "shared/util/random.h"

namespace bimodal {

TrainingSet MakeTrainingSet(const RadioSetup& setup, const std::vector<Report>& reports,
                            const std::vector<TruthRecord>& truth,
                            const std::string& reports_source) {
  std::unordered_map<std::string, const TruthRecord*> truth_by_id;
  for (const TruthRecord& record : truth) truth_by_id[record.report_id] = &record;
  std::unordered_map<const RadioCell*, int> index_of;
  for (size_t i = 0; i < setup.cells().size(); ++i) {
    index_of[&setup.cells()[i]] = static_cast<int>(i);
  }
  TrainingSet set;
  std::map<double, int64_t> histogram;  // rss -> links
  for (const Report& report : reports) {
    set.max_reported = std::max(set.max_reported, static_cast<int>(report.cells.size()));
    const auto found = truth_by_id.find(report.report_id);
    if (found == truth_by_id.end()) {
      ++set.reports_without_truth;
      continue;
    }
    const RadioObservation observation = setup.Observe(report);
    set.unknown_cells += static_cast<int64_t>(observation.unknown_cell_ids.size());
    if (observation.links.empty()) {
      ++set.reports_without_known_cell;
      continue;
    }
    TrainingReport out;
    out.report_id = report.report_id;
    out.track_id = report.track_id.value_or("");
    out.listed = static_cast<int>(report.cells.size());
    Geodetic ground = found->second->position;
    ground.alt_m = 0.0;
    out.position_in_enu = setup.frame().ToEnu(ground).head<2>();
    for (const RadioLink& link : observation.links) {
      out.heard.emplace_back(index_of.at(link.cell), link.rss_dbm);
      ++histogram[link.rss_dbm];
    }
    set.links += static_cast<int64_t>(out.heard.size());
    set.reports.push_back(std::move(out));
  }
  if (set.reports.empty()) {
    throw InputError(reports_source, 0, "report_id",
                     "no report has both a truth and a cell of the cells table: nothing to learn");
  }
  const auto top = histogram.rbegin();
  if (histogram.size() >= 2 && top->second >= 20 && top->second > std::next(top)->second) {
    set.saturation_dbm = top->first;
  }
  if (histogram.size() >= 2) {
    std::vector<double> gaps;
    for (auto it = std::next(histogram.begin()); it != histogram.end(); ++it) {
      gaps.push_back(it->first - std::prev(it)->first);
    }
    const double smallest = *std::min_element(gaps.begin(), gaps.end());
    const auto small = std::count_if(gaps.begin(), gaps.end(),
                                     [smallest](double gap) { return gap < smallest + 1e-6; });
    if (smallest >= 0.5 && 10 * small >= static_cast<int64_t>(gaps.size())) {
      set.level_step_db = smallest;
    }
  }
  const double floor_rank = 0.001 * static_cast<double>(set.links);
  int64_t below = 0;
  for (const auto& [rss_dbm, count] : histogram) {
    below += count;
    if (static_cast<double>(below) > floor_rank) {
      set.floor_dbm = rss_dbm;
      break;
    }
  }
  return set;
}

int TrackFold(const std::string& track_id, int folds) {
  if (track_id.empty() || folds <= 1) return 0;
  const bool digits =
      std::all_of(track_id.begin(), track_id.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (digits && track_id.size() <= 18) {
    return static_cast<int>(std::stoll(track_id) % folds);
  }
  return static_cast<int>(StableHash(track_id) % static_cast<uint64_t>(folds));
}

std::vector<std::vector<int>> CellsHeardNear(const TrainingSet& set, int num_cells,
                                             double radius_m) {
  // Buckets of radius_m: the 3 x 3 around a report hold every report within
  // radius_m.
  std::map<std::pair<int64_t, int64_t>, std::vector<size_t>> buckets;
  auto bucket_of = [radius_m](const Eigen::Vector2d& p) {
    return std::make_pair(static_cast<int64_t>(std::floor(p.x() / radius_m)),
                          static_cast<int64_t>(std::floor(p.y() / radius_m)));
  };
  for (size_t r = 0; r < set.reports.size(); ++r) {
    buckets[bucket_of(set.reports[r].position_in_enu)].push_back(r);
  }
  std::vector<std::vector<int>> out(set.reports.size());
  std::vector<bool> seen(static_cast<size_t>(num_cells), false);
  for (size_t r = 0; r < set.reports.size(); ++r) {
    const Eigen::Vector2d& p = set.reports[r].position_in_enu;
    const auto [bx, by] = bucket_of(p);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto found = buckets.find({bx + dx, by + dy});
        if (found == buckets.end()) continue;
        for (const size_t other : found->second) {
          if ((set.reports[other].position_in_enu - p).squaredNorm() > radius_m * radius_m) {
            continue;
          }
          for (const auto& heard : set.reports[other].heard) {
            if (!seen[heard.first]) {
              seen[heard.first] = true;
              out[r].push_back(heard.first);
            }
          }
        }
      }
    }
    std::sort(out[r].begin(), out[r].end());
    for (const int c : out[r]) seen[c] = false;
  }
  return out;
}

TrainingSet SelectFold(const TrainingSet& set, int fold, int folds, bool keep) {
  TrainingSet out = set;
  out.reports.clear();
  out.links = 0;
  for (const TrainingReport& report : set.reports) {
    if ((TrackFold(report.track_id, folds) == fold) != keep) continue;
    out.links += static_cast<int64_t>(report.heard.size());
    out.reports.push_back(report);
  }
  return out;
}

}  // namespace bimodal
