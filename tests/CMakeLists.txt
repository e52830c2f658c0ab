# Tests mirror the source tree. Labels: unit (fast, self-contained), realdata
# (reads ../shared/data, skips visibly without it), pipeline (the commands end
# to end on a simulated scene; minutes, so release only, not under asan),
# eval (long; never in CI). fuzz/: the fuzz targets, with BIMODAL_BUILD_FUZZERS (asan preset).
add_subdirectory(helpers)
add_subdirectory(shared)
add_subdirectory(mapper)
add_subdirectory(localizer)
add_subdirectory(tools)
add_subdirectory(corpus)
if(BIMODAL_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
