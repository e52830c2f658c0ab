# The bad-input corpus (issue 12): every command against a table of broken
# inputs, through the built commands.
bimodal_test(bad_input_test LABEL unit
  SOURCES bad_input_test.cc
  DEPS bimodal::sim bimodal::map bimodal::camera opencv_imgcodecs)
# Determinism: one map built twice, one street located twice, byte for byte.
bimodal_test(determinism_test LABEL unit
  SOURCES determinism_test.cc
  DEPS bimodal::simulator)
