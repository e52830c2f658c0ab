# The mapper pipeline as a library (tools and tests call it as functions) and
# a thin command.
bimodal_library(mapper_lib
  SOURCES build_info.cc export.cc frame_geotags.cc frames.cc front_end.cc geo_register.cc geotag_outliers.cc import_colmap.cc key_frames.cc
          align.cc build.cc bundle_adjustment.cc incremental_sfm.cc reconstruction.cc
          verify.cc
  DEPS bimodal::map bimodal::tables bimodal::features bimodal::estimators bimodal::geodesy opencv_videoio
  PRIVATE_DEPS Ceres::ceres opencv_calib3d opencv_imgcodecs nlohmann_json::nlohmann_json)
bimodal_executable(mapper SOURCES main.cc DEPS bimodal::mapper_lib CLI11::CLI11 nlohmann_json::nlohmann_json)
