# Cells and propagation models: what the simulator generates radio data with
# and the localizer positions with (the very same models).
bimodal_library(radio
  SOURCES cell.cc propagation.cc empirical_models.cc model_file.cc
  DEPS bimodal::util bimodal::geodesy bimodal::tables Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
