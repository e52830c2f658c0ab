# Shared by all tests: seeded random source, Eigen matchers, temporary folders,
# the real-data path, and the synthetic-scene generator.
add_library(bimodal_test_helpers
  random.cc run_command.cc temp_dir.cc test_data.cc)
add_library(bimodal::test_helpers ALIAS bimodal_test_helpers)
target_include_directories(bimodal_test_helpers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bimodal_test_helpers
  PUBLIC bimodal::util bimodal::geometry bimodal::camera bimodal::synthetic GTest::gtest GTest::gmock Eigen3::Eigen
    nlohmann_json::nlohmann_json
  PRIVATE bimodal_warnings)
target_compile_definitions(bimodal_test_helpers PRIVATE
  BIMODAL_DEFAULT_DATA_DIR="${BIMODAL_DATA_DIR}"
  BIMODAL_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BIMODAL_DEFAULT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
