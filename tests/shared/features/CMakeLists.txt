bimodal_test(grid_sift_test LABEL unit SOURCES grid_sift_test.cc
  DEPS bimodal::features opencv_imgproc)
bimodal_test(grid_sift_realdata_test LABEL realdata SOURCES grid_sift_realdata_test.cc
  DEPS bimodal::features opencv_imgcodecs opencv_imgproc)
bimodal_test(signature_realdata_test LABEL realdata SOURCES signature_realdata_test.cc
  DEPS bimodal::features opencv_imgcodecs)
bimodal_test(signature_test LABEL unit SOURCES signature_test.cc
  DEPS bimodal::features opencv_imgproc)
