bimodal_test(sample_model_test LABEL unit SOURCES sample_model_test.cc
  DEPS bimodal::sim bimodal::tables)
bimodal_test(render_test LABEL unit SOURCES render_test.cc DEPS bimodal::sim_render)
bimodal_test(radio_sim_test LABEL unit SOURCES radio_sim_test.cc DEPS bimodal::sim_radio)
bimodal_test(simulate_test LABEL unit SOURCES simulate_test.cc
  DEPS bimodal::simulator bimodal::tables bimodal::map opencv_imgcodecs opencv_videoio)
# The evaluation's quick variant (issue 11): that it still runs end to end
# and that its tables are complete and sane (tools/evaluate-all --quick
# checks them and exits 3 if not). Minutes: label pipeline.
add_test(NAME EvaluateAllQuick
  COMMAND ${PROJECT_SOURCE_DIR}/tools/evaluate-all --quick --bin ${PROJECT_BINARY_DIR}/bin
          --work ${PROJECT_BINARY_DIR}/eval-quick)
set_tests_properties(EvaluateAllQuick PROPERTIES LABELS pipeline TIMEOUT 1800)
