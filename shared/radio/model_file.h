// The radio model file: which propagation model the localizer positions with,
// its parameters globally and per cell, and the correlation of shadowing
// between cells. JSON, written by calibration (or by hand) and read by the
// localizer's radio commands:
//
//   {"format": "bimodal-radio-model", "version": 1,
//    "model": "log-distance",            // or "cost231-hata",
//                                        // "3gpp-38.901-uma", "3gpp-38.901-umi"
//    "parameters": {"ref_power_dbm": 15, "path_loss_exponent": 3.5,
//                   "shadowing_sigma_db": 6},
//    "shadowing_correlation": 0.5,       // rho of eq. 6, between any two cells
//    "receiver_height_m": 1.5,
//    "cells": {"6188-26050": {"path_loss_exponent": 3.1, "shadowing_sigma_db": 7}},
//    "source": "free text: how the parameters were obtained"}
//
// Parameters by model (all optional; absent ones keep the defaults of the
// options structs in propagation.h and empirical_models.h):
//   log-distance:    ref_power_dbm, path_loss_exponent, shadowing_sigma_db, min_distance_m
//   cost231-hata:    eirp_dbm, frequency_mhz, metropolitan (bool), shadowing_sigma_db,
//                    min_distance_m
//   3gpp-38.901-*:   condition ("los" or "nlos"), eirp_dbm, frequency_mhz,
//                    shadowing_sigma_db (absent: the table's sigma_SF)
// Per cell: height_m, ref_power_dbm, path_loss_exponent, shadowing_sigma_db,
// eirp_dbm, frequency_mhz; these override the cells table (a value the
// model does not use, e.g. ref_power_dbm under cost231-hata, has no effect).
// An unknown key anywhere is refused, so that a misspelt parameter is not
// silently ignored; values out of their plausible range (propagation.h) too.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shared/radio/cell.h"
#include "shared/radio/empirical_models.h"
#include "shared/radio/propagation.h"

namespace bimodal {

enum class PropagationKind { kLogDistance, kCost231Hata, kTr38901Uma, kTr38901Umi };

// "log-distance", "cost231-hata", "3gpp-38.901-uma", "3gpp-38.901-umi".
std::string PropagationKindName(PropagationKind kind);
std::optional<PropagationKind> ParsePropagationKind(const std::string& name);

struct CellModelOverride {
  std::optional<double> height_m;
  std::optional<double> ref_power_dbm;
  std::optional<double> path_loss_exponent;
  std::optional<double> shadowing_sigma_db;
  std::optional<double> eirp_dbm;
  std::optional<double> frequency_mhz;
};

struct RadioModelSpec {
  PropagationKind kind = PropagationKind::kLogDistance;
  // Only the struct of `kind` is used.
  LogDistanceOptions log_distance;
  Cost231HataOptions cost231_hata;
  Tr38901Options tr38901;
  // rho in [0, 1): the shadowing of two cells at one place correlates by it
  // (one common and one own component per cell, as the simulator draws it).
  double shadowing_correlation = 0.0;
  double receiver_height_m = kDefaultReceiverHeightM;
  std::map<std::string, CellModelOverride> cells;
  std::string source;

  // Throws ConfigError naming the field.
  void Check() const;
};

// Throws InputError(path, line, "json.path", ...) for malformed or out-of-range
// content, IoError if unreadable.
RadioModelSpec ReadRadioModelFile(const std::string& path);
RadioModelSpec ParseRadioModel(const std::string& json_text, const std::string& name);

// Pretty JSON of `spec` (ParseRadioModel reads it back to an equal spec).
std::string RadioModelJson(const RadioModelSpec& spec);

// The model `spec` names. Throws ConfigError if its options fail Check().
std::shared_ptr<const PropagationModel> MakePropagationModel(const RadioModelSpec& spec);

// Sets the per-cell values of `spec` on the cells with those ids. Returns the
// ids of `spec.cells` that name no cell (so a caller can warn about them).
std::vector<std::string> ApplyCellOverrides(const RadioModelSpec& spec,
                                            std::vector<RadioCell>& cells);

}  // namespace bimodal
