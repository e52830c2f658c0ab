bimodal_test(radio_test LABEL unit SOURCES radio_placeholder_test.cc DEPS bimodal::radio)
