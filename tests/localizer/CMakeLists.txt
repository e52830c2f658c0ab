bimodal_test(inputs_test LABEL unit SOURCES inputs_test.cc
  DEPS bimodal::localizer_lib nlohmann_json::nlohmann_json)
bimodal_test(localizer_command_test LABEL unit SOURCES localizer_command_test.cc
  DEPS bimodal::map bimodal::synthetic nlohmann_json::nlohmann_json opencv_imgcodecs)
add_dependencies(localizer_command_test localizer)
bimodal_test(inputs_realdata_test LABEL realdata SOURCES inputs_realdata_test.cc
  DEPS bimodal::localizer_lib nlohmann_json::nlohmann_json)
bimodal_test(vision_realdata_test LABEL realdata SOURCES vision_realdata_test.cc
  DEPS bimodal::localizer_lib bimodal::mapper_lib)
bimodal_test(vision_sample_test LABEL pipeline SOURCES vision_sample_test.cc
  DEPS bimodal::map bimodal::tables nlohmann_json::nlohmann_json)
add_dependencies(vision_sample_test simulate mapper localizer)
bimodal_test(vision_test LABEL unit SOURCES vision_test.cc
  DEPS bimodal::localizer_lib bimodal::synthetic opencv_imgproc)
bimodal_test(radio_estimators_test LABEL unit SOURCES radio_estimators_test.cc
  DEPS bimodal::localizer_lib)
bimodal_test(radio_command_test LABEL unit SOURCES radio_command_test.cc
  DEPS bimodal::util bimodal::geodesy bimodal::tables nlohmann_json::nlohmann_json)
add_dependencies(radio_command_test localizer evaluate crb)
bimodal_test(radio_realdata_test LABEL realdata SOURCES radio_realdata_test.cc
  DEPS bimodal::localizer_lib bimodal::eval)
bimodal_test(fingerprint_test LABEL unit SOURCES fingerprint_test.cc
  DEPS bimodal::localizer_lib bimodal::sim_radio)
bimodal_test(radio_crossval_realdata_test LABEL realdata SOURCES radio_crossval_realdata_test.cc
  DEPS bimodal::eval_radio bimodal::eval bimodal::localizer_lib)
bimodal_test(particle_filter_test LABEL unit SOURCES particle_filter_test.cc
  DEPS bimodal::localizer_lib)
bimodal_test(fusion_test LABEL unit SOURCES fusion_test.cc
  DEPS bimodal::localizer_lib)
