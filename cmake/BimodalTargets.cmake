# Helpers that give every target of the project the same shape.

add_library(bimodal_warnings INTERFACE)
target_compile_options(bimodal_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough
  $<$<BOOL:${BIMODAL_WERROR}>:-Werror>)

# bimodal_library(<name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Creates bimodal_<name> with alias bimodal::<name>. Includes are spelled from the
# project root ("shared/util/error.h"). DEPS are public: list only layers below.
function(bimodal_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(bimodal_${name} ${ARG_SOURCES})
  add_library(bimodal::${name} ALIAS bimodal_${name})
  target_include_directories(bimodal_${name} PUBLIC
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(bimodal_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} bimodal_warnings)
endfunction()

# bimodal_executable(<name> SOURCES ... DEPS ...): a command; output in <build>/bin.
function(bimodal_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} bimodal_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# bimodal_test(<name> LABEL unit|realdata|eval SOURCES ... DEPS ...)
# A GoogleTest executable, each test registered with CTest under LABEL. The
# data folder is not put into the tests' environment, so $BIMODAL_DATA of the
# caller reaches them; without it they use BIMODAL_DATA_DIR (compiled in).
function(bimodal_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_LABEL MATCHES "^(unit|realdata|pipeline|eval)$")
    message(FATAL_ERROR "bimodal_test(${name}): LABEL must be unit, realdata, pipeline or eval")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} bimodal::test_helpers GTest::gtest_main
                        GTest::gmock bimodal_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${ARG_LABEL}
               ENVIRONMENT "BIMODAL_BIN=${PROJECT_BINARY_DIR}/bin;BIMODAL_SOURCE=${PROJECT_SOURCE_DIR}")
endfunction()
