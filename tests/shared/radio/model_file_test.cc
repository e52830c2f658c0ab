#include "shared/radio/model_file.h"

#include <gtest/gtest.h>

#include "shared/util/error.h"
#include "tests/helpers/expect_input_error.h"

namespace bimodal {
namespace {

TEST(RadioModelFile, RoundTripsEveryModelAndItsCells) {
  for (const PropagationKind kind : {PropagationKind::kLogDistance, PropagationKind::kCost231Hata,
                                     PropagationKind::kTr38901Uma, PropagationKind::kTr38901Umi}) {
    RadioModelSpec spec;
    spec.kind = kind;
    spec.log_distance.path_loss_exponent = 2.7;
    spec.cost231_hata.metropolitan = true;
    spec.tr38901.condition = LineOfSight::kLos;
    spec.tr38901.shadowing_sigma_db = 5.5;
    spec.shadowing_correlation = 0.4;
    spec.cells["6188-26050"].path_loss_exponent = 3.1;
    spec.cells["6188-26050"].eirp_dbm = 50.0;
    spec.source = "test";
    const RadioModelSpec back = ParseRadioModel(RadioModelJson(spec), "model.json");
    EXPECT_EQ(RadioModelJson(back), RadioModelJson(spec));
    const auto model = MakePropagationModel(back);
    EXPECT_EQ(back.kind, kind);
    EXPECT_NE(model->name().find(kind == PropagationKind::kLogDistance   ? "log-distance"
                                 : kind == PropagationKind::kCost231Hata ? "cost231-hata"
                                 : kind == PropagationKind::kTr38901Uma  ? "uma-los"
                                                                         : "umi-los"),
              std::string::npos)
        << model->name();
  }
}

TEST(RadioModelFile, CellValuesOverrideTheTable) {
  RadioModelSpec spec;
  spec.cells["a"].shadowing_sigma_db = 9.0;
  spec.cells["a"].height_m = 12.0;
  spec.cells["gone"].path_loss_exponent = 3.0;
  std::vector<RadioCell> cells(2);
  cells[0].cell_id = "a";
  cells[0].height_m = 30.0;
  cells[1].cell_id = "b";
  const std::vector<std::string> unmatched = ApplyCellOverrides(spec, cells);
  EXPECT_EQ(unmatched, std::vector<std::string>{"gone"});
  EXPECT_EQ(cells[0].shadowing_sigma_db, 9.0);
  EXPECT_EQ(cells[0].height_m, 12.0);
  EXPECT_FALSE(cells[1].shadowing_sigma_db.has_value());
  EXPECT_EQ(MakePropagationModel(spec)->ShadowingSigmaDb(cells[0]), 9.0);
}

TEST(RadioModelFile, RefusesBadFilesNamingTheField) {
  const std::string head = R"({"format": "bimodal-radio-model", "version": 1, )";
  using testing::ExpectInputError;
  ExpectInputError([&] { ParseRadioModel("{", "m.json"); }, "m.json", 0, "", "not valid JSON");
  // Found by fuzzing: a number beyond a double's range is nlohmann's
  // out_of_range, not a parse_error, and escaped as an internal error.
  ExpectInputError([&] { ParseRadioModel(head + R"("version": 3.3e33333})", "m.json"); }, "m.json",
                   0, "", "not valid JSON");
  ExpectInputError([&] { ParseRadioModel(head + R"("model": "okumura"})", "m.json"); }, "m.json", 0,
                   "model", "unknown model");
  ExpectInputError([&] { ParseRadioModel(R"({"format": "x", "version": 1})", "m.json"); }, "m.json",
                   0, "format", "bimodal-radio-model");
  ExpectInputError(
      [&] {
        ParseRadioModel(head + R"("model": "log-distance", "parameters": {"n": 3}})", "m.json");
      },
      "m.json", 0, "parameters.n", "unknown key");
  ExpectInputError(
      [&] {
        ParseRadioModel(head + R"("model": "cost231-hata", "parameters": {"metropolitan": "yes"}})",
                        "m.json");
      },
      "m.json", 0, "parameters.metropolitan", "true or false");
  ExpectInputError(
      [&] {
        ParseRadioModel(head + R"("model": "3gpp-38.901-uma", "parameters": {"condition": "x"}})",
                        "m.json");
      },
      "m.json", 0, "parameters.condition", "los");
  ExpectInputError(
      [&] {
        ParseRadioModel(
            head + R"("model": "log-distance", "cells": {"a": {"path_loss_exponent": -1}}})",
            "m.json");
      },
      "m.json", 0, "cells.a.path_loss_exponent", "must be in [0.1, 10]");
  ExpectInputError(
      [&] {
        ParseRadioModel(head + R"("model": "log-distance", "shadowing_correlation": 1.0})",
                        "m.json");
      },
      "m.json", 0, "shadowing_correlation", "[0, 1)");
  ExpectInputError(
      [&] {
        ParseRadioModel(R"({"format": "bimodal-radio-model", "version": 1.5, "model": "x"})",
                        "m.json");
      },
      "m.json", 0, "version", "format version 1.5 is not supported");
  ExpectInputError(
      [&] {
        ParseRadioModel(
            head + R"("model": "log-distance", "parameters": {"shadowing_sigma_db": -2}})",
            "m.json");
      },
      "m.json", 0, "parameters", "shadowing_sigma_db");
}

}  // namespace
}  // namespace bimodal
