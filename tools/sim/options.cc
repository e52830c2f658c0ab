#include "tools/sim/options.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "shared/util/error.h"

namespace bimodal {
namespace {

using nlohmann::json;

// Every options struct lists its fields once, here; the visitors below turn
// the list into JSON writing and strict JSON reading.
template <typename V>
void VisitFields(V& v, Geodetic& o) {
  v("lat_deg", o.lat_deg);
  v("lon_deg", o.lon_deg);
  v("alt_m", o.alt_m);
}

template <typename V>
void VisitFields(V& v, SceneOptions& o) {
  v("origin", o.origin);
  v("layout", o.layout);
  v("blocks_east", o.blocks_east);
  v("blocks_north", o.blocks_north);
  v("block_length_m", o.block_length_m);
  v("block_depth_m", o.block_depth_m);
  v("street_width_m", o.street_width_m);
  v("building_width_min_m", o.building_width_min_m);
  v("building_width_max_m", o.building_width_max_m);
  v("building_height_min_m", o.building_height_min_m);
  v("building_height_max_m", o.building_height_max_m);
  v("setback_max_m", o.setback_max_m);
  v("texel_size_m", o.texel_size_m);
  v("parked_cars_per_100m", o.parked_cars_per_100m);
  v("poles_per_100m", o.poles_per_100m);
  v("trees_per_100m", o.trees_per_100m);
  v("texture_folder", o.texture_folder);
}

template <typename V>
void VisitFields(V& v, CameraOptions& o) {
  v("width", o.width);
  v("height", o.height);
  v("hfov_deg", o.hfov_deg);
  v("distortion", o.distortion);
}

template <typename V>
void VisitFields(V& v, ImagingOptions& o) {
  v("noise_sigma", o.noise_sigma);
  v("blur_sigma_px", o.blur_sigma_px);
  v("exposure_jitter", o.exposure_jitter);
  v("jpeg_quality", o.jpeg_quality);
}

template <typename V>
void VisitFields(V& v, VideoOptions& o) {
  v("camera", o.camera);
  v("imaging", o.imaging);
  v("frames", o.frames);
  v("speed_mps", o.speed_mps);
  v("camera_height_m", o.camera_height_m);
  v("yaw_offset_deg", o.yaw_offset_deg);
  v("pitch_deg", o.pitch_deg);
  v("lane_offset_m", o.lane_offset_m);
  v("write_video", o.write_video);
  v("write_frames", o.write_frames);
  v("gps_sigma_m", o.gps_sigma_m);
  v("gps_vertical_sigma_m", o.gps_vertical_sigma_m);
  v("gps_correlation_s", o.gps_correlation_s);
  v("gps_rate_hz", o.gps_rate_hz);
}

template <typename V>
void VisitFields(V& v, ShotOptions& o) {
  v("camera", o.camera);
  v("imaging", o.imaging);
  v("count", o.count);
  v("per_track", o.per_track);
  v("occluded", o.occluded);
  v("lighting_share", o.lighting_share);
  v("occluded_fraction_min", o.occluded_fraction_min);
  v("occluded_fraction_max", o.occluded_fraction_max);
  v("zoom_max", o.zoom_max);
  v("yaw_spread_deg", o.yaw_spread_deg);
  v("height_min_m", o.height_min_m);
  v("height_max_m", o.height_max_m);
  v("min_facade_share", o.min_facade_share);
  v("min_facade_distance_m", o.min_facade_distance_m);
}

template <typename V>
void VisitFields(V& v, TrackOptions& o) {
  v("count", o.count);
  v("reports", o.reports);
  v("interval_min_s", o.interval_min_s);
  v("interval_max_s", o.interval_max_s);
  v("walking_speed_mps", o.walking_speed_mps);
  v("driving_speed_mps", o.driving_speed_mps);
  v("driving_share", o.driving_share);
}

// The layout area (area_min/max_in_enu) is not a field: the simulator sets it
// to the city's bounding box.
template <typename V>
void VisitFields(V& v, RadioSimOptions& o) {
  v("num_cells", o.num_cells);
  v("area_margin_m", o.area_margin_m);
  v("min_site_spacing_m", o.min_site_spacing_m);
  v("antenna_height_min_m", o.antenna_height_min_m);
  v("antenna_height_max_m", o.antenna_height_max_m);
  v("ref_power_mean_dbm", o.ref_power_mean_dbm);
  v("ref_power_spread_db", o.ref_power_spread_db);
  v("path_loss_exponent_mean", o.path_loss_exponent_mean);
  v("path_loss_exponent_spread", o.path_loss_exponent_spread);
  v("shadowing_sigma_db", o.shadowing_sigma_db);
  v("shadowing_correlation", o.shadowing_correlation);
  v("decorrelation_distance_m", o.decorrelation_distance_m);
  v("grid_spacing_per_decorrelation", o.grid_spacing_per_decorrelation);
  v("grid_padding_decorrelations", o.grid_padding_decorrelations);
  v("fading_sigma_db", o.fading_sigma_db);
  v("quantization_step_db", o.quantization_step_db);
  v("sensitivity_dbm", o.sensitivity_dbm);
  v("saturation_dbm", o.saturation_dbm);
  v("max_cells_per_report", o.max_cells_per_report);
  v("receiver_height_m", o.receiver_height_m);
}

template <typename V>
void VisitFields(V& v, SimulationOptions& o) {
  v("seed", o.seed);
  v("scene", o.scene);
  v("video", o.video);
  v("shots", o.shots);
  v("tracks", o.tracks);
  v("radio", o.radio);
}

struct FieldNames {
  std::set<std::string> names;
  template <typename T>
  void operator()(const char* name, T& /*value*/) {
    names.insert(name);
  }
};

struct ToJson {
  json& out;
  template <typename T>
  void operator()(const char* name, T& value) {
    if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string> &&
                  !std::is_same_v<T, std::vector<double>>) {
      json child = json::object();
      ToJson visitor{child};
      VisitFields(visitor, value);
      out[name] = std::move(child);
    } else {
      out[name] = value;
    }
  }
};

// Reads the fields present in `in` (a JSON object), refusing unknown ones and
// wrong types; absent fields keep their value.
struct FromJson {
  const json& in;
  std::string path;    // of `in`, e.g. "video.camera."
  std::string origin;  // file name or "--set"

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw ConfigError(origin + ": " + field + ": " + message);
  }

  template <typename T>
  void operator()(const char* name, T& value) {
    const auto it = in.find(name);
    if (it == in.end()) return;
    const std::string field = path + name;
    if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string> &&
                  !std::is_same_v<T, std::vector<double>>) {
      if (!it->is_object()) Fail(field, "expected an object");
      Read(*it, field + ".", value);
    } else {
      ReadValue(*it, field, value);
    }
  }

  template <typename T>
  void Read(const json& object, const std::string& prefix, T& value) const {
    FieldNames names;
    VisitFields(names, value);
    for (const auto& item : object.items()) {
      if (names.names.count(item.key()) == 0) Fail(prefix + item.key(), "unknown field");
    }
    FromJson visitor{object, prefix, origin};
    VisitFields(visitor, value);
  }

  template <typename T>
  void ReadValue(const json& j, const std::string& field, T& value) const {
    if constexpr (std::is_same_v<T, bool>) {
      if (!j.is_boolean()) Fail(field, "expected true or false");
      value = j.get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!j.is_number_integer()) Fail(field, "expected an integer");
      if constexpr (std::is_unsigned_v<T>) {
        if (!j.is_number_unsigned() && j.get<int64_t>() < 0) {
          Fail(field, "expected an integer >= 0");
        }
        value = j.get<T>();  // uint64_t: every non-negative JSON integer fits
      } else {
        // nlohmann keeps non-negative integers as unsigned.
        const bool fits =
            j.is_number_unsigned()
                ? j.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<T>::max())
                : j.get<int64_t>() >= std::numeric_limits<T>::min() &&
                      j.get<int64_t>() <= std::numeric_limits<T>::max();
        if (!fits) Fail(field, "integer out of range");
        const auto wide =
            j.is_number_unsigned() ? static_cast<int64_t>(j.get<uint64_t>()) : j.get<int64_t>();
        value = static_cast<T>(wide);
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!j.is_number()) Fail(field, "expected a number");
      value = j.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!j.is_string()) Fail(field, "expected a string");
      value = j.get<std::string>();
    } else {
      if (!j.is_array()) Fail(field, "expected an array of numbers");
      value.clear();
      for (const json& element : j) {
        if (!element.is_number()) Fail(field, "expected an array of numbers");
        value.push_back(element.get<double>());
      }
    }
  }
};

void CheckCamera(const CameraOptions& camera, const std::string& name) {
  CheckOption(camera.width >= 16 && camera.height >= 16, name + ".width/height must be >= 16 px");
  CheckOption(camera.hfov_deg > 5.0 && camera.hfov_deg < 150.0,
              name + ".hfov_deg must be in (5, 150)");
  const size_t n = camera.distortion.size();
  CheckOption(n == 0 || n == 4 || n == 5 || n == 8,
              name + ".distortion must have 0, 4, 5 or 8 coefficients");
}

void CheckImaging(const ImagingOptions& imaging, const std::string& name) {
  CheckOption(imaging.noise_sigma >= 0 && imaging.blur_sigma_px >= 0,
              name + ".noise_sigma and blur_sigma_px must be >= 0");
  CheckOption(imaging.exposure_jitter >= 0 && imaging.exposure_jitter < 1,
              name + ".exposure_jitter must be in [0, 1)");
  CheckOption(imaging.jpeg_quality >= 1 && imaging.jpeg_quality <= 100,
              name + ".jpeg_quality must be in [1, 100]");
}

}  // namespace

void SimulationOptions::Check() const {
  CheckGeodetic(scene.origin, "scene.origin");
  CheckOption(scene.layout == "street" || scene.layout == "grid",
              "scene.layout must be \"street\" or \"grid\"");
  CheckOption(scene.blocks_east >= 1 && scene.blocks_north >= 1 && scene.blocks_east <= 20 &&
                  scene.blocks_north <= 20,
              "scene.blocks_east and blocks_north must be in [1, 20]");
  CheckOption(scene.block_length_m >= 10 && scene.block_depth_m >= 10,
              "scene.block_length_m and block_depth_m must be >= 10 m");
  CheckOption(scene.street_width_m >= 6, "scene.street_width_m must be >= 6 m");
  CheckOption(
      scene.building_width_min_m >= 2 && scene.building_width_max_m >= scene.building_width_min_m,
      "scene.building_width_min_m must be >= 2 m and <= building_width_max_m");
  CheckOption(scene.building_height_min_m >= 2 &&
                  scene.building_height_max_m >= scene.building_height_min_m,
              "scene.building_height_min_m must be >= 2 m and <= building_height_max_m");
  CheckOption(scene.setback_max_m >= 0, "scene.setback_max_m must be >= 0");
  CheckOption(scene.texel_size_m >= 0.005 && scene.texel_size_m <= 0.5,
              "scene.texel_size_m must be in [0.005, 0.5]");
  CheckOption(
      scene.parked_cars_per_100m >= 0 && scene.poles_per_100m >= 0 && scene.trees_per_100m >= 0,
      "scene object densities must be >= 0");
  CheckCamera(video.camera, "video.camera");
  CheckCamera(shots.camera, "shots.camera");
  CheckImaging(video.imaging, "video.imaging");
  CheckImaging(shots.imaging, "shots.imaging");
  CheckOption(video.frames >= 2 && video.frames <= 99999,
              "video.frames must be in [2, 99999] (frame_NNNNN.jpg)");
  CheckOption(video.speed_mps > 0, "video.speed_mps must be > 0");
  CheckOption(video.camera_height_m > 0, "video.camera_height_m must be > 0");
  CheckOption(video.lane_offset_m >= 0 && video.lane_offset_m < scene.street_width_m / 2,
              "video.lane_offset_m must be in [0, street_width_m / 2)");
  // accuracy_m = 0 means "unknown" in geotag files: near-perfect GPS is 0.01.
  CheckOption(video.gps_sigma_m > 0, "video.gps_sigma_m must be > 0 (accuracy_m of the geotags)");
  CheckOption(video.gps_vertical_sigma_m >= 0, "video.gps_vertical_sigma_m must be >= 0");
  CheckOption(video.gps_correlation_s >= 0, "video.gps_correlation_s must be >= 0");
  CheckOption(video.gps_rate_hz > 0, "video.gps_rate_hz must be > 0");
  CheckOption(shots.count >= 0 && shots.per_track >= 0, "shots.count and per_track must be >= 0");
  CheckOption(shots.count + static_cast<int64_t>(shots.per_track) * tracks.count <= 9999,
              "shots.count + shots.per_track * tracks.count must be <= 9999 (shot_NNNN.jpg)");
  CheckOption(shots.occluded >= 0 && shots.occluded <= shots.count,
              "shots.occluded must be in [0, shots.count]");
  CheckOption(shots.lighting_share >= 0 && shots.lighting_share <= 1,
              "shots.lighting_share must be in [0, 1]");
  CheckOption(shots.occluded_fraction_min >= 0 &&
                  shots.occluded_fraction_max >= shots.occluded_fraction_min &&
                  shots.occluded_fraction_max <= 0.95,
              "shots.occluded_fraction_min/max must satisfy 0 <= min <= max <= 0.95");
  CheckOption(shots.zoom_max >= 1, "shots.zoom_max must be >= 1");
  CheckOption(shots.height_min_m > 0 && shots.height_max_m >= shots.height_min_m,
              "shots.height_min_m must be > 0 and <= height_max_m");
  CheckOption(shots.min_facade_share >= 0 && shots.min_facade_share <= 1,
              "shots.min_facade_share must be in [0, 1]");
  CheckOption(shots.min_facade_distance_m >= 0, "shots.min_facade_distance_m must be >= 0");
  CheckOption(tracks.count >= 0 && tracks.reports >= 1, "tracks.count >= 0, tracks.reports >= 1");
  CheckOption(tracks.interval_min_s > 0 && tracks.interval_max_s >= tracks.interval_min_s,
              "tracks.interval_min_s must be > 0 and <= interval_max_s");
  CheckOption(tracks.walking_speed_mps > 0 && tracks.driving_speed_mps > 0,
              "track speeds must be > 0");
  CheckOption(tracks.driving_share >= 0 && tracks.driving_share <= 1,
              "tracks.driving_share must be in [0, 1]");
  CheckOption(shots.per_track == 0 || tracks.reports >= shots.per_track,
              "tracks.reports must be >= shots.per_track");
  radio.Check();
}

std::vector<std::string> PresetNames() { return {"sample", "city"}; }

SimulationOptions PresetOptions(const std::string& name) {
  SimulationOptions options;  // the defaults are the sample
  options.radio.num_cells = 7;
  options.radio.max_cells_per_report = 6;  // a GSM NMR: serving cell and 5 neighbours
  options.radio.area_margin_m = 600.0;
  if (name == "sample") return options;
  CheckOption(name == "city", "unknown preset \"" + name + "\" (known: sample, city)");
  options.scene.layout = "grid";
  options.scene.street_width_m = 18.0;
  options.video.camera = {1024, 768, 64.0, {-0.05, 0.01, 0.0, 0.0}};
  options.video.frames = 2000;
  options.video.speed_mps = 8.0;  // driving
  options.video.lane_offset_m = 4.0;
  options.video.camera_height_m = 1.5;
  options.shots.camera = {1024, 768, 60.0, {-0.03, 0.0, 0.0, 0.0}};
  options.shots.count = 500;
  options.shots.occluded = 125;
  options.shots.per_track = 5;
  options.tracks.count = 20;
  options.tracks.reports = 500;
  options.tracks.driving_share = 0.5;
  options.radio.num_cells = 30;
  options.radio.area_margin_m = 800.0;
  return options;
}

std::string OptionsToJson(const SimulationOptions& options) {
  json out = json::object();
  ToJson visitor{out};
  SimulationOptions copy = options;
  VisitFields(visitor, copy);
  return out.dump(2) + "\n";
}

void ApplyScenarioJson(const std::string& json_text, const std::string& origin,
                       SimulationOptions& options) {
  json tree;
  try {
    tree = json::parse(json_text);
  } catch (const json::parse_error& error) {
    // A file that is not JSON is input refused (exit 3), naming its line; a
    // field out of range is an option (ConfigError, exit 5).
    const size_t end = std::min<size_t>(error.byte, json_text.size());
    const auto line = 1 + std::count(json_text.begin(),
                                     json_text.begin() + static_cast<std::ptrdiff_t>(end), '\n');
    throw InputError(origin, line, "", std::string("not valid JSON: ") + error.what());
  } catch (const json::exception& error) {  // out_of_range: a number beyond a double's
    throw InputError(origin, 0, "", std::string("not valid JSON: ") + error.what());
  }
  if (!tree.is_object()) throw ConfigError(origin + ": a scenario must be a JSON object");
  FromJson reader{tree, "", origin};
  reader.Read(tree, "", options);
}

void ApplyOverride(const std::string& assignment, SimulationOptions& options) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw ConfigError("--set " + assignment + ": expected key.path=value");
  }
  const std::string path = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  json value;
  try {
    value = json::parse(text);
  } catch (const json::exception&) {
    value = text;  // a bare word (or a number beyond a double's range) is a string
  }
  // Build {"a": {"b": value}} from "a.b".
  std::vector<std::string> keys;
  for (size_t begin = 0;;) {
    const size_t dot = path.find('.', begin);
    keys.push_back(path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (keys.back().empty()) throw ConfigError("--set " + assignment + ": empty field name");
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  json tree = std::move(value);
  for (auto key = keys.rbegin(); key != keys.rend(); ++key) {
    tree = json::object({{*key, std::move(tree)}});
  }
  ApplyScenarioJson(tree.dump(), "--set " + path, options);
}

Camera MakeCamera(const CameraOptions& options) {
  Camera camera;
  camera.width = options.width;
  camera.height = options.height;
  constexpr double kDegToRad = M_PI / 180.0;
  camera.fx = 0.5 * options.width / std::tan(0.5 * options.hfov_deg * kDegToRad);
  camera.fy = camera.fx;
  camera.cx = 0.5 * (options.width - 1);
  camera.cy = 0.5 * (options.height - 1);
  bool any = false;
  for (const double k : options.distortion) any = any || k != 0.0;
  if (any) camera.distortion = options.distortion;
  return camera;
}

}  // namespace bimodal
