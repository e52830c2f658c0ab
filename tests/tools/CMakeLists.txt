bimodal_test(sample_model_test LABEL unit SOURCES sample_model_test.cc
  DEPS bimodal::sim bimodal::tables)
bimodal_test(render_test LABEL unit SOURCES render_test.cc DEPS bimodal::sim_render)
bimodal_test(radio_sim_test LABEL unit SOURCES radio_sim_test.cc DEPS bimodal::sim_radio)
bimodal_test(simulate_test LABEL unit SOURCES simulate_test.cc
  DEPS bimodal::simulator bimodal::tables bimodal::map opencv_imgcodecs opencv_videoio)
