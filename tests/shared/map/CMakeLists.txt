# tests for shared/map
bimodal_test(map_test LABEL unit SOURCES map_test.cc DEPS bimodal::map)
bimodal_test(map_file_test LABEL unit SOURCES map_file_test.cc DEPS bimodal::map)
bimodal_test(binary_io_test LABEL unit SOURCES binary_io_test.cc DEPS bimodal::map)

# COLMAP text model, PCD and GeoJSON export. The PCD test reads back with PCL:
# pcl_io and pcl_common by file (see shared/map/CMakeLists.txt), headers SYSTEM.
bimodal_test(colmap_io_test LABEL unit SOURCES colmap_io_test.cc DEPS bimodal::map)
bimodal_test(pcd_export_test LABEL unit SOURCES pcd_export_test.cc
  DEPS bimodal::map ${PCL_IO_LIBRARY} ${PCL_COMMON_LIBRARY})
target_include_directories(pcd_export_test SYSTEM PRIVATE ${PCL_COMMON_INCLUDE_DIR})
target_compile_definitions(pcd_export_test PRIVATE ${PCL_DEFINITIONS})
bimodal_test(geojson_test LABEL unit SOURCES geojson_test.cc
  DEPS bimodal::map bimodal::geodesy nlohmann_json::nlohmann_json)
bimodal_test(colmap_io_realdata_test LABEL realdata SOURCES colmap_io_realdata_test.cc
  DEPS bimodal::map)
bimodal_test(map_summary_test LABEL unit SOURCES map_summary_test.cc
  DEPS bimodal::map bimodal::sim nlohmann_json::nlohmann_json)
