bimodal_library(features
  SOURCES grid_sift.cc signature.cc matching.cc
  DEPS bimodal::util bimodal::map opencv_core
  PRIVATE_DEPS opencv_features2d opencv_imgproc)
