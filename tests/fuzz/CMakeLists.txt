# Fuzz targets (issue 12). Built in the asan preset only: clang, with
# AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link) in every library. tools/fuzz
# runs them for a time budget; CTest runs each once over its seeds (written
# by fuzz_seeds) and the inputs in regressions/<target>/, the findings kept
# after their fix (label unit, so under asan in CI).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BIMODAL_BUILD_FUZZERS needs clang (libFuzzer); use the asan preset")
endif()

# An object library, so that its LLVMFuzzerInitialize is in every target.
add_library(bimodal_fuzz_support OBJECT fuzz_support.cc)
target_include_directories(bimodal_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bimodal_fuzz_support PUBLIC bimodal::util PRIVATE bimodal_warnings)

add_executable(fuzz_seeds write_seeds.cc)
target_link_libraries(fuzz_seeds PRIVATE bimodal_fuzz_support bimodal::localizer_lib bimodal::simulator bimodal::sim
                      opencv_imgcodecs opencv_imgproc opencv_videoio bimodal_warnings)
set_target_properties(fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
add_test(NAME fuzz.seeds COMMAND fuzz_seeds ${PROJECT_BINARY_DIR}/fuzz/seeds)
set_tests_properties(fuzz.seeds PROPERTIES LABELS unit FIXTURES_SETUP fuzz_seeds)

# bimodal_fuzzer(<target> DEPS ...): <target>_fuzzer from <target>_fuzzer.cc,
# in <build>/fuzz, and its CTest run over seeds and regressions.
function(bimodal_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE ${ARG_DEPS} bimodal_fuzz_support bimodal_warnings)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  set(inputs ${PROJECT_BINARY_DIR}/fuzz/seeds/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz.${name} COMMAND ${name}_fuzzer -runs=0 ${inputs})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS unit FIXTURES_REQUIRED fuzz_seeds)
endfunction()

bimodal_fuzzer(map_file DEPS bimodal::map)
bimodal_fuzzer(colmap_text DEPS bimodal::map)
bimodal_fuzzer(intrinsics DEPS bimodal::camera)
bimodal_fuzzer(cells_csv DEPS bimodal::tables)
bimodal_fuzzer(geotags_csv DEPS bimodal::tables)
bimodal_fuzzer(reports_csv DEPS bimodal::tables)
bimodal_fuzzer(shots_csv DEPS bimodal::tables)
bimodal_fuzzer(truth_csv DEPS bimodal::tables)
bimodal_fuzzer(eval_results DEPS bimodal::eval)
bimodal_fuzzer(geolocation_json DEPS bimodal::tables)
bimodal_fuzzer(radio_model DEPS bimodal::radio)
bimodal_fuzzer(fingerprint_model DEPS bimodal::localizer_lib)
bimodal_fuzzer(shot_image DEPS bimodal::localizer_lib)
bimodal_fuzzer(video_frames DEPS bimodal::mapper_lib)
