// What a simulated scenario is made of: the scene, the reference video, the
// query shots, the phone tracks and the radio network, all from one seed.
// Presets `sample` and `city` fix the sizes other issues measure against; a
// scenario file (JSON, the same tree as `scenario.json` in every output) or
// `--set key.path=value` overrides any field.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "shared/camera/camera.h"
#include "shared/geodesy/geodesy.h"
#include "tools/sim/radio_sim.h"

namespace bimodal {

struct SceneOptions {
  // Default origin: University of Waterloo, where the paper was written.
  Geodetic origin{43.4723, -80.5449, 330.0};
  std::string layout = "street";  // "street": one street; "grid": blocks_east x blocks_north
  int blocks_east = 4;            // grid only
  int blocks_north = 4;           // grid only
  double block_length_m = 60.0;   // east-west size of a block (street: the street's length)
  double block_depth_m = 60.0;    // north-south size of a block
  double street_width_m = 16.0;   // facade to facade
  double building_width_min_m = 8.0;
  double building_width_max_m = 18.0;
  double building_height_min_m = 7.0;
  double building_height_max_m = 18.0;
  double setback_max_m = 1.0;         // facades step back from the block edge by up to this
  double texel_size_m = 0.025;        // facade texture resolution
  double parked_cars_per_100m = 5.0;  // per side of a street
  double poles_per_100m = 3.0;
  double trees_per_100m = 2.0;
  // Real photographs used as facade material; "" or a folder without usable
  // images falls back to procedural textures. Debian's opencv-doc ships these.
  std::string texture_folder = "/usr/share/doc/opencv-doc/examples/data";
};

struct CameraOptions {
  int width = 640;
  int height = 480;
  double hfov_deg = 64.0;  // horizontal field of view; fx = fy from it, principal point centred
  // OpenCV distortion k1 k2 p1 p2 (all zero: no distortion)
  std::vector<double> distortion = {-0.05, 0.01, 0.0, 0.0};
};

// Photometric effects of one kind of image (see RenderOptions).
struct ImagingOptions {
  double noise_sigma = 2.0;  // grey levels
  double blur_sigma_px = 0.5;
  double exposure_jitter = 0.1;  // gain uniform in [1 - j, 1 + j] per image
  int jpeg_quality = 95;
};

struct VideoOptions {
  CameraOptions camera;
  ImagingOptions imaging;
  int frames = 150;
  double speed_mps = 1.4;        // walking; the frame rate follows from it
  double camera_height_m = 1.6;  // above the ground
  double yaw_offset_deg = 45.0;  // camera heading left of the direction of travel
  double pitch_deg = 5.0;        // up
  double lane_offset_m = 5.0;    // right of the street's centreline (driving on the right)
  bool write_video = true;       // video.mp4 (MPEG-4 part 2 through FFmpeg)
  bool write_frames = true;      // frames/frame_NNNNN.jpg
  // GPS of the geotags: a first-order Gauss-Markov error per axis with this
  // 1-sigma and correlation time, sampled at gps_rate_hz.
  double gps_sigma_m = 3.0;  // per horizontal axis; written as accuracy_m
  double gps_vertical_sigma_m = 5.0;
  double gps_correlation_s = 10.0;  // 0: white noise
  double gps_rate_hz = 1.0;
};

struct ShotOptions {
  CameraOptions camera;
  ImagingOptions imaging;
  int count = 20;                      // independent query shots, each with its own report
  int per_track = 3;                   // further shots taken along each track
  int occluded = 5;                    // of `count`, shots with people or moving cars in front
  double lighting_share = 0.25;        // share of all shots with strong exposure/gamma change
  double occluded_fraction_min = 0.1;  // target range of the image covered by occluders
  double occluded_fraction_max = 0.6;
  double zoom_max = 1.5;         // focal length up to this times the camera's
  double yaw_spread_deg = 50.0;  // heading off the facade normal, uniform +/-
  double height_min_m = 1.3;
  double height_max_m = 1.8;
  double min_facade_share = 0.4;       // of sampled rays that must hit a facade ...
  double min_facade_distance_m = 4.0;  // ... at least this far away (no close-ups)
};

struct TrackOptions {
  int count = 2;
  int reports = 200;            // per track
  double interval_min_s = 1.0;  // between reports, uniform
  double interval_max_s = 2.0;
  double walking_speed_mps = 1.4;
  double driving_speed_mps = 8.0;
  double driving_share = 0.0;  // share of tracks that drive instead of walking
};

struct SimulationOptions {
  uint64_t seed = 1;
  SceneOptions scene;
  VideoOptions video;
  ShotOptions shots;
  TrackOptions tracks;
  RadioSimOptions radio;

  void Check() const;  // throws ConfigError naming the field
};

// "sample" or "city"; throws ConfigError for another name.
SimulationOptions PresetOptions(const std::string& name);
std::vector<std::string> PresetNames();

// The options as a JSON tree (the scenario file format), pretty-printed.
std::string OptionsToJson(const SimulationOptions& options);
// Applies a scenario: a JSON object with any subset of the tree's fields.
// Unknown fields and wrong types throw ConfigError naming `origin` and the
// field path (e.g. "video.camera.width"); text that is not JSON throws
// InputError naming `origin` and the line.
void ApplyScenarioJson(const std::string& json_text, const std::string& origin,
                       SimulationOptions& options);
// Applies "key.path=value" (value parsed as JSON, else taken as a string).
void ApplyOverride(const std::string& assignment, SimulationOptions& options);

// The pinhole camera the options describe.
Camera MakeCamera(const CameraOptions& options);

}  // namespace bimodal
