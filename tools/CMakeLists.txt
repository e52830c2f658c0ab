# tools/: the simulation framework, sample data, evaluation and benchmarks.

# The synthetic scene alone (no map), so the test helpers can use it cheaply.
bimodal_library(synthetic
  SOURCES sim/synthetic_scene.cc sim/pose_problems.cc
  DEPS bimodal::util bimodal::geometry bimodal::camera)
bimodal_library(sim
  SOURCES sim/sample_model.cc
  DEPS bimodal::synthetic bimodal::map)
# The simulator (issue 4): scene types and rendering, radio generation, and
# the scenario generator behind the `simulate` command.
bimodal_library(sim_render
  SOURCES sim/scene.cc sim/render.cc sim/raycast.cc sim/landmarks.cc
  DEPS bimodal::util bimodal::geometry bimodal::geodesy bimodal::camera opencv_core opencv_imgproc)
bimodal_library(sim_radio
  SOURCES sim/radio_sim.cc
  DEPS bimodal::radio bimodal::tables bimodal::util)
bimodal_library(simulator
  SOURCES sim/options.cc sim/textures.cc sim/city.cc sim/paths.cc sim/gps.cc sim/shots.cc
          sim/simulate.cc sim/exif_writer.cc
  DEPS bimodal::sim_render bimodal::sim_radio bimodal::map bimodal::camera
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs opencv_videoio PkgConfig::EXIV2)
bimodal_executable(simulate SOURCES simulate.cc DEPS bimodal::simulator CLI11::CLI11)
bimodal_executable(make-sample SOURCES make_sample.cc DEPS bimodal::sim CLI11::CLI11)
# Evaluation (issues 8-11): results against ground truth.
bimodal_library(eval
  SOURCES eval/metrics.cc
  DEPS bimodal::tables bimodal::geodesy nlohmann_json::nlohmann_json)
bimodal_executable(evaluate SOURCES evaluate.cc
  DEPS bimodal::eval CLI11::CLI11 nlohmann_json::nlohmann_json)
# Grouped cross-validation of the radio estimators on drive tests (issue 9).
bimodal_library(eval_radio
  SOURCES eval/radio_crossval.cc
  DEPS bimodal::localizer_lib nlohmann_json::nlohmann_json)
bimodal_executable(crossval SOURCES crossval.cc
  DEPS bimodal::eval_radio bimodal::eval bimodal::localizer_cli CLI11::CLI11 nlohmann_json::nlohmann_json)
# The Cramer-Rao bound of radio positioning at the true positions (issue 11).
bimodal_executable(crb SOURCES crb.cc
  DEPS bimodal::localizer_lib bimodal::eval CLI11::CLI11 nlohmann_json::nlohmann_json)

# Benchmarks (Google Benchmark): kernels against baselines run side by side.
if(BIMODAL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  bimodal_executable(core_bench SOURCES bench/core_bench.cc
    DEPS bimodal::sim bimodal::tables benchmark::benchmark opencv_calib3d)
  # tools/bench/p3p: the P3P solvers and absolute-pose RANSAC against OpenCV.
  bimodal_executable(p3p SOURCES bench/p3p_bench.cc bench/p3p_ransac_bench.cc
    DEPS bimodal::estimators bimodal::synthetic benchmark::benchmark opencv_calib3d)
  # tools/bench/features: grid SIFT against plain OpenCV SIFT on a real image.
  bimodal_executable(features_bench SOURCES bench/features_bench.cc
    DEPS bimodal::features benchmark::benchmark opencv_features2d opencv_imgcodecs opencv_imgproc)
  # tools/bench/radio: the radio estimators against the centroid baseline.
  bimodal_executable(radio_bench SOURCES bench/radio_bench.cc
    DEPS bimodal::localizer_lib bimodal::sim_radio benchmark::benchmark)
  target_compile_definitions(features_bench PRIVATE
    BIMODAL_DEFAULT_DATA_DIR="${BIMODAL_DATA_DIR}")
endif()
