bimodal_test(radio_test LABEL unit SOURCES cell_test.cc propagation_test.cc DEPS bimodal::radio)
