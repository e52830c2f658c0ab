#include "shared/radio/model_file.h"

#include <cmath>
#include <functional>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/numbers.h"

namespace bimodal {
namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kFormat = "bimodal-radio-model";
constexpr int kVersion = 1;

struct KindName {
  PropagationKind kind;
  const char* name;
};
constexpr KindName kKindNames[] = {
    {PropagationKind::kLogDistance, "log-distance"},
    {PropagationKind::kCost231Hata, "cost231-hata"},
    {PropagationKind::kTr38901Uma, "3gpp-38.901-uma"},
    {PropagationKind::kTr38901Umi, "3gpp-38.901-umi"},
};

// Reads members of the file's JSON with errors that name the JSON path; the
// line is 0 (JSON values carry no line once parsed).
class ModelReader {
 public:
  explicit ModelReader(const std::string& name) : name_(name) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& message) const {
    throw InputError(name_, 0, path, message);
  }

  void ExpectObject(const Json& value, const std::string& path) const {
    if (!value.is_object()) Fail(path, std::string("expected an object, got ") + value.type_name());
  }

  // Refuses members of `object` outside `known`.
  void OnlyKeys(const Json& object, const std::string& path,
                const std::set<std::string>& known) const {
    for (const auto& [key, value] : object.items()) {
      if (known.count(key) == 0) Fail(Join(path, key), "unknown key");
    }
  }

  std::optional<double> Number(const Json& object, const std::string& path,
                               const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) return std::nullopt;
    if (!it->is_number()) {
      Fail(Join(path, key), std::string("expected a number, got ") + it->type_name());
    }
    const double value = it->get<double>();
    if (!std::isfinite(value)) Fail(Join(path, key), "must be finite");
    return value;
  }

  std::optional<std::string> String(const Json& object, const std::string& path,
                                    const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) return std::nullopt;
    if (!it->is_string()) {
      Fail(Join(path, key), std::string("expected a string, got ") + it->type_name());
    }
    return it->get<std::string>();
  }

  std::optional<bool> Bool(const Json& object, const std::string& path,
                           const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) return std::nullopt;
    if (!it->is_boolean()) {
      Fail(Join(path, key), std::string("expected true or false, got ") + it->type_name());
    }
    return it->get<bool>();
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  const std::string& name_;
};

void Set(const std::optional<double>& value, double& target) {
  if (value) target = *value;
}

void ReadParameters(const ModelReader& reader, const Json& parameters, RadioModelSpec& spec) {
  const std::string path = "parameters";
  reader.ExpectObject(parameters, path);
  switch (spec.kind) {
    case PropagationKind::kLogDistance: {
      reader.OnlyKeys(
          parameters, path,
          {"ref_power_dbm", "path_loss_exponent", "shadowing_sigma_db", "min_distance_m"});
      LogDistanceOptions& options = spec.log_distance;
      Set(reader.Number(parameters, path, "ref_power_dbm"), options.ref_power_dbm);
      Set(reader.Number(parameters, path, "path_loss_exponent"), options.path_loss_exponent);
      Set(reader.Number(parameters, path, "shadowing_sigma_db"), options.shadowing_sigma_db);
      Set(reader.Number(parameters, path, "min_distance_m"), options.min_distance_m);
      break;
    }
    case PropagationKind::kCost231Hata: {
      reader.OnlyKeys(
          parameters, path,
          {"eirp_dbm", "frequency_mhz", "metropolitan", "shadowing_sigma_db", "min_distance_m"});
      Cost231HataOptions& options = spec.cost231_hata;
      Set(reader.Number(parameters, path, "eirp_dbm"), options.eirp_dbm);
      Set(reader.Number(parameters, path, "frequency_mhz"), options.frequency_mhz);
      if (const auto metropolitan = reader.Bool(parameters, path, "metropolitan")) {
        options.metropolitan = *metropolitan;
      }
      Set(reader.Number(parameters, path, "shadowing_sigma_db"), options.shadowing_sigma_db);
      Set(reader.Number(parameters, path, "min_distance_m"), options.min_distance_m);
      break;
    }
    case PropagationKind::kTr38901Uma:
    case PropagationKind::kTr38901Umi: {
      reader.OnlyKeys(parameters, path,
                      {"condition", "eirp_dbm", "frequency_mhz", "shadowing_sigma_db"});
      Tr38901Options& options = spec.tr38901;
      if (const auto condition = reader.String(parameters, path, "condition")) {
        if (*condition == "los") {
          options.condition = LineOfSight::kLos;
        } else if (*condition == "nlos") {
          options.condition = LineOfSight::kNlos;
        } else {
          reader.Fail("parameters.condition",
                      "expected \"los\" or \"nlos\", got \"" + *condition + "\"");
        }
      }
      Set(reader.Number(parameters, path, "eirp_dbm"), options.eirp_dbm);
      Set(reader.Number(parameters, path, "frequency_mhz"), options.frequency_mhz);
      options.shadowing_sigma_db = reader.Number(parameters, path, "shadowing_sigma_db");
      break;
    }
  }
}

CellModelOverride ReadCell(const ModelReader& reader, const Json& cell, const std::string& path) {
  reader.ExpectObject(cell, path);
  reader.OnlyKeys(cell, path,
                  {"height_m", "ref_power_dbm", "path_loss_exponent", "shadowing_sigma_db",
                   "eirp_dbm", "frequency_mhz"});
  CellModelOverride values;
  values.height_m = reader.Number(cell, path, "height_m");
  values.ref_power_dbm = reader.Number(cell, path, "ref_power_dbm");
  values.path_loss_exponent = reader.Number(cell, path, "path_loss_exponent");
  values.shadowing_sigma_db = reader.Number(cell, path, "shadowing_sigma_db");
  values.eirp_dbm = reader.Number(cell, path, "eirp_dbm");
  values.frequency_mhz = reader.Number(cell, path, "frequency_mhz");
  const auto within = [&](const std::optional<double>& value, const char* key, double low,
                          double high) {
    if (value && !(*value >= low && *value <= high)) {
      reader.Fail(ModelReader::Join(path, key),
                  "must be in [" + FormatShortest(low) + ", " + FormatShortest(high) + "]");
    }
  };
  within(values.height_m, "height_m", 0.0, 1000.0);
  within(values.ref_power_dbm, "ref_power_dbm", -kMaxAbsPowerDbm, kMaxAbsPowerDbm);
  within(values.path_loss_exponent, "path_loss_exponent", kMinPathLossExponent,
         kMaxPathLossExponent);
  within(values.shadowing_sigma_db, "shadowing_sigma_db", 0.0, kMaxShadowingSigmaDb);
  within(values.eirp_dbm, "eirp_dbm", -kMaxAbsPowerDbm, kMaxAbsPowerDbm);
  within(values.frequency_mhz, "frequency_mhz", 1.0, 100000.0);
  return values;
}

Json ParametersJson(const RadioModelSpec& spec) {
  Json parameters = Json::object();
  switch (spec.kind) {
    case PropagationKind::kLogDistance:
      parameters["ref_power_dbm"] = spec.log_distance.ref_power_dbm;
      parameters["path_loss_exponent"] = spec.log_distance.path_loss_exponent;
      parameters["shadowing_sigma_db"] = spec.log_distance.shadowing_sigma_db;
      parameters["min_distance_m"] = spec.log_distance.min_distance_m;
      break;
    case PropagationKind::kCost231Hata:
      parameters["eirp_dbm"] = spec.cost231_hata.eirp_dbm;
      parameters["frequency_mhz"] = spec.cost231_hata.frequency_mhz;
      parameters["metropolitan"] = spec.cost231_hata.metropolitan;
      parameters["shadowing_sigma_db"] = spec.cost231_hata.shadowing_sigma_db;
      parameters["min_distance_m"] = spec.cost231_hata.min_distance_m;
      break;
    case PropagationKind::kTr38901Uma:
    case PropagationKind::kTr38901Umi:
      parameters["condition"] = spec.tr38901.condition == LineOfSight::kLos ? "los" : "nlos";
      parameters["eirp_dbm"] = spec.tr38901.eirp_dbm;
      parameters["frequency_mhz"] = spec.tr38901.frequency_mhz;
      if (spec.tr38901.shadowing_sigma_db) {
        parameters["shadowing_sigma_db"] = *spec.tr38901.shadowing_sigma_db;
      }
      break;
  }
  return parameters;
}

}  // namespace

std::string PropagationKindName(PropagationKind kind) {
  for (const KindName& entry : kKindNames) {
    if (entry.kind == kind) return entry.name;
  }
  return "unknown";
}

std::optional<PropagationKind> ParsePropagationKind(const std::string& name) {
  for (const KindName& entry : kKindNames) {
    if (name == entry.name) return entry.kind;
  }
  return std::nullopt;
}

void RadioModelSpec::Check() const {
  CheckOption(std::isfinite(shadowing_correlation) && shadowing_correlation >= 0.0 &&
                  shadowing_correlation < 1.0,
              "radio model shadowing_correlation must be in [0, 1)");
  CheckOption(std::isfinite(receiver_height_m) && receiver_height_m >= 0.0,
              "radio model receiver_height_m must be finite and >= 0");
  switch (kind) {
    case PropagationKind::kLogDistance:
      log_distance.Check();
      break;
    case PropagationKind::kCost231Hata:
      cost231_hata.Check();
      break;
    case PropagationKind::kTr38901Uma:
    case PropagationKind::kTr38901Umi:
      tr38901.Check();
      break;
  }
}

RadioModelSpec ParseRadioModel(const std::string& json_text, const std::string& name) {
  const ModelReader reader(name);
  Json root;
  try {
    root = Json::parse(json_text);
  } catch (const Json::parse_error& error) {
    // nlohmann's message carries the line and column of the fault.
    reader.Fail("", std::string("not valid JSON: ") + error.what());
  } catch (const Json::exception& error) {
    // A number beyond a double's range (out_of_range; found by fingerprint_model_fuzzer).
    reader.Fail("", std::string("not valid JSON: ") + error.what());
  }
  reader.ExpectObject(root, "");
  reader.OnlyKeys(root, "",
                  {"format", "version", "model", "parameters", "shadowing_correlation",
                   "receiver_height_m", "cells", "source"});
  if (reader.String(root, "", "format") != std::string(kFormat)) {
    reader.Fail("format", std::string("expected \"") + kFormat + "\"");
  }
  const std::optional<double> version = reader.Number(root, "", "version");
  if (!version) reader.Fail("version", "missing");
  if (*version != kVersion) {
    reader.Fail("version", "format version " + FormatShortest(*version) +
                               " is not supported (this build reads version " +
                               std::to_string(kVersion) + ")");
  }
  RadioModelSpec spec;
  const std::optional<std::string> model = reader.String(root, "", "model");
  if (!model) reader.Fail("model", "missing");
  const std::optional<PropagationKind> kind = ParsePropagationKind(*model);
  if (!kind) {
    reader.Fail("model", "unknown model \"" + *model +
                             "\" (log-distance, cost231-hata, 3gpp-38.901-uma, 3gpp-38.901-umi)");
  }
  spec.kind = *kind;
  if (const auto it = root.find("parameters"); it != root.end()) {
    ReadParameters(reader, *it, spec);
  }
  Set(reader.Number(root, "", "shadowing_correlation"), spec.shadowing_correlation);
  if (!(spec.shadowing_correlation >= 0.0 && spec.shadowing_correlation < 1.0)) {
    reader.Fail("shadowing_correlation", "must be in [0, 1)");
  }
  Set(reader.Number(root, "", "receiver_height_m"), spec.receiver_height_m);
  if (!(spec.receiver_height_m >= 0.0 && spec.receiver_height_m <= 1000.0)) {
    reader.Fail("receiver_height_m", "must be in [0, 1000]");
  }
  if (const auto it = root.find("cells"); it != root.end()) {
    reader.ExpectObject(*it, "cells");
    for (const auto& [cell_id, cell] : it->items()) {
      spec.cells[cell_id] = ReadCell(reader, cell, "cells." + cell_id);
    }
  }
  spec.source = reader.String(root, "", "source").value_or("");
  try {
    spec.Check();
  } catch (const ConfigError& error) {
    reader.Fail("parameters", error.what());
  }
  return spec;
}

RadioModelSpec ReadRadioModelFile(const std::string& path) {
  return ParseRadioModel(ReadFileToString(path), path);
}

std::string RadioModelJson(const RadioModelSpec& spec) {
  Json root;
  root["format"] = kFormat;
  root["version"] = kVersion;
  root["model"] = PropagationKindName(spec.kind);
  root["parameters"] = ParametersJson(spec);
  root["shadowing_correlation"] = spec.shadowing_correlation;
  root["receiver_height_m"] = spec.receiver_height_m;
  Json cells = Json::object();
  for (const auto& [cell_id, values] : spec.cells) {
    Json cell = Json::object();
    const auto put = [&](const char* key, const std::optional<double>& value) {
      if (value) cell[key] = *value;
    };
    put("height_m", values.height_m);
    put("ref_power_dbm", values.ref_power_dbm);
    put("path_loss_exponent", values.path_loss_exponent);
    put("shadowing_sigma_db", values.shadowing_sigma_db);
    put("eirp_dbm", values.eirp_dbm);
    put("frequency_mhz", values.frequency_mhz);
    cells[cell_id] = std::move(cell);
  }
  root["cells"] = std::move(cells);
  if (!spec.source.empty()) root["source"] = spec.source;
  return root.dump(2) + "\n";
}

std::shared_ptr<const PropagationModel> MakePropagationModel(const RadioModelSpec& spec) {
  switch (spec.kind) {
    case PropagationKind::kLogDistance:
      return std::make_shared<LogDistanceModel>(spec.log_distance);
    case PropagationKind::kCost231Hata:
      return std::make_shared<Cost231HataModel>(spec.cost231_hata);
    case PropagationKind::kTr38901Uma:
    case PropagationKind::kTr38901Umi: {
      Tr38901Options options = spec.tr38901;
      options.scenario =
          spec.kind == PropagationKind::kTr38901Uma ? Tr38901Scenario::kUma : Tr38901Scenario::kUmi;
      return std::make_shared<Tr38901Model>(options);
    }
  }
  throw ConfigError("radio model: unknown propagation kind");
}

std::vector<std::string> ApplyCellOverrides(const RadioModelSpec& spec,
                                            std::vector<RadioCell>& cells) {
  std::unordered_map<std::string, RadioCell*> by_id;
  for (RadioCell& cell : cells) by_id[cell.cell_id] = &cell;
  std::vector<std::string> unmatched;
  for (const auto& [cell_id, values] : spec.cells) {
    const auto it = by_id.find(cell_id);
    if (it == by_id.end()) {
      unmatched.push_back(cell_id);
      continue;
    }
    RadioCell& cell = *it->second;
    if (values.height_m) cell.height_m = *values.height_m;
    if (values.ref_power_dbm) cell.ref_power_dbm = values.ref_power_dbm;
    if (values.path_loss_exponent) cell.path_loss_exponent = values.path_loss_exponent;
    if (values.shadowing_sigma_db) cell.shadowing_sigma_db = values.shadowing_sigma_db;
    if (values.eirp_dbm) cell.eirp_dbm = values.eirp_dbm;
    if (values.frequency_mhz) cell.frequency_mhz = values.frequency_mhz;
  }
  return unmatched;
}

}  // namespace bimodal
