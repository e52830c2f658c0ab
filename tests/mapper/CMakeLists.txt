bimodal_test(import_colmap_test LABEL unit SOURCES import_colmap_test.cc
  DEPS bimodal::mapper_lib bimodal::sim)
bimodal_test(mapper_command_test LABEL unit SOURCES mapper_command_test.cc
  DEPS bimodal::sim nlohmann_json::nlohmann_json)
add_dependencies(mapper_command_test mapper)
bimodal_test(verify_realdata_test LABEL realdata SOURCES verify_realdata_test.cc
  DEPS bimodal::mapper_lib opencv_imgcodecs)
bimodal_test(verify_test LABEL unit SOURCES verify_test.cc DEPS bimodal::mapper_lib bimodal::synthetic)
bimodal_test(key_frames_test LABEL unit SOURCES key_frames_test.cc
  DEPS bimodal::mapper_lib bimodal::simulator)
bimodal_test(front_end_test LABEL unit SOURCES front_end_test.cc
  DEPS bimodal::mapper_lib bimodal::simulator nlohmann_json::nlohmann_json)
add_dependencies(front_end_test mapper)
bimodal_test(frame_geotags_test LABEL unit SOURCES frame_geotags_test.cc DEPS bimodal::mapper_lib)
bimodal_test(front_end_realdata_test LABEL realdata SOURCES front_end_realdata_test.cc
  DEPS bimodal::mapper_lib)
bimodal_test(geo_register_test LABEL unit SOURCES geo_register_test.cc
  DEPS bimodal::mapper_lib bimodal::synthetic)
bimodal_test(bundle_adjustment_test LABEL unit SOURCES bundle_adjustment_test.cc
  DEPS bimodal::mapper_lib bimodal::synthetic)
bimodal_test(incremental_sfm_test LABEL unit SOURCES incremental_sfm_test.cc
  DEPS bimodal::mapper_lib bimodal::synthetic)
bimodal_test(align_test LABEL unit SOURCES align_test.cc DEPS bimodal::mapper_lib)
bimodal_test(build_test LABEL unit SOURCES build_test.cc
  DEPS bimodal::mapper_lib bimodal::simulator nlohmann_json::nlohmann_json)
add_dependencies(build_test mapper)
bimodal_test(build_realdata_test LABEL realdata SOURCES build_realdata_test.cc DEPS bimodal::mapper_lib)
