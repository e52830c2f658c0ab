# Tests mirror the source tree. Labels: unit (fast, self-contained), realdata
# (reads ../shared/data, skips visibly without it), pipeline (the commands end
# to end on a simulated scene; minutes, so release only, not under asan),
# eval (long; never in CI).
add_subdirectory(helpers)
add_subdirectory(shared)
add_subdirectory(mapper)
add_subdirectory(localizer)
add_subdirectory(tools)
