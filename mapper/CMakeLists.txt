# The mapper pipeline as a library (tools and tests call it as functions) and
# a thin command.
bimodal_library(mapper_lib
  SOURCES build_info.cc export.cc import_colmap.cc verify.cc
  DEPS bimodal::map bimodal::tables bimodal::features bimodal::estimators
  PRIVATE_DEPS opencv_calib3d)
bimodal_executable(mapper SOURCES main.cc DEPS bimodal::mapper_lib CLI11::CLI11)
