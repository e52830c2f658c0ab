// The estimators on a radio fingerprint (issue 9), behind the RadioEstimator
// interface of radio_estimators.h:
//   fingerprint  maximum likelihood on the fingerprint's likelihood
//                (fingerprint.h): the grid posterior of ml over the search
//                area within the fingerprint's grid, its heaviest node, the
//                posterior's covariance about it and the radius holding the
//                coverage of its mass. Never coarse: the fingerprint knows
//                where one or two cells are heard (and where others are not),
//                and the radius says how well;
//   knn          nearest-neighbour fingerprinting: the mean position of the
//                k training reports nearest in signal space (Euclidean over
//                the union of their cells, an unheard cell at the
//                sensitivity floor), with the radius measured on held-out
//                tracks (a baseline).
// And the training that calibrates both radii on held-out tracks.
#pragma once

#include <memory>

#include "localizer/fingerprint.h"
#include "localizer/radio_estimators.h"

namespace bimodal {

struct FingerprintTrainingOptions {
  FingerprintOptions fingerprint;
  // The estimators' options (coverage, grid) the radii are calibrated for.
  RadioEstimatorOptions estimator;
  // Held-out validation: tracks whose inner fold (a hash of the track id,
  // independent of TrackFold's folds) is 0 of `validation_folds`, at most
  // `max_validation_reports` of their reports, evenly spread.
  int validation_folds = 4;
  int max_validation_reports = 300;

  void Check() const;  // ConfigError naming the field
};

// The fingerprint of `training` with its tempering and the
// nearest-neighbour radius calibrated: a model trained on the training
// tracks outside the validation fold places the validation reports; the
// temperature t is the largest in (0, 1] at which the fingerprint radius
// holds the truth of `coverage` of them (the posterior's radius grows about
// as 1 / sqrt(t): two rounds of that scaling from t = 1), and the
// nearest-neighbour radius the coverage quantile of its errors there. Then
// the model is trained again on all of `training`. With fewer than two
// tracks the validation reports are every `validation_folds`-th report
// instead, which is optimistic (neighbouring reports of one track are
// alike), and logged as such.
FingerprintModel TrainFingerprint(const RadioSetup& setup, const TrainingSet& training,
                                  const FingerprintTrainingOptions& options);

// The search area of `observation` (SearchBox) within the fingerprint's
// grid; the whole grid when they do not overlap.
EnuBox FingerprintSearchBox(const FingerprintModel& model, const RadioObservation& observation,
                            const RadioContext& context, const RadioEstimatorOptions& options);

// Whether `method` needs a fingerprint (fingerprint, knn).
bool IsFingerprintMethod(RadioMethod method);

// Any radio estimator: the fingerprint methods on `model` (ConfigError when
// it is null), the others by MakeRadioEstimator.
std::unique_ptr<RadioEstimator> MakeAnyRadioEstimator(
    RadioMethod method, const RadioEstimatorOptions& options,
    std::shared_ptr<const FingerprintModel> model);

// `model` must be bound to the setup whose observations and context the
// estimator gets. Throws ConfigError for options that fail Check() or a
// method other than kFingerprint and kNearestNeighbours.
std::unique_ptr<RadioEstimator> MakeFingerprintEstimator(
    RadioMethod method, const RadioEstimatorOptions& options,
    std::shared_ptr<const FingerprintModel> model);

}  // namespace bimodal
