# The localizer pipeline as a library and a thin command.
bimodal_library(localizer_lib
  SOURCES inputs.cc shot.cc retrieval.cc landmark_index.cc vision.cc debug_image.cc
  DEPS bimodal::map bimodal::tables bimodal::features bimodal::estimators bimodal::camera
    opencv_core opencv_flann nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc)
bimodal_executable(localizer SOURCES main.cc DEPS bimodal::localizer_lib CLI11::CLI11)
