bimodal_test(radio_test LABEL unit SOURCES cell_test.cc propagation_test.cc model_file_test.cc empirical_models_test.cc
  DEPS bimodal::radio)
