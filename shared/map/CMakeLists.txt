bimodal_library(map
  SOURCES map.cc binary_io.cc map_file.cc colmap_io.cc geojson.cc map_summary.cc pose_json.cc
  DEPS bimodal::util bimodal::geometry bimodal::geodesy bimodal::camera nlohmann_json::nlohmann_json)

# PCL only in pcd_export.cc (STYLE.md 7). Debian's imported targets pcl_io and
# pcl_common carry VTK, Qt and OpenNI in their link interface (and VTK::mpi
# breaks generation without MPI), so neither they nor ${PCL_LIBRARIES} are used:
# an OBJECT library compiles that one file with PCL's headers (SYSTEM) and
# definitions, and bimodal_map links the two library files by path
# (PCL_IO_LIBRARY and PCL_COMMON_LIBRARY, cache variables set by PCLConfig);
# their own dependencies come from the shared objects' DT_NEEDED entries.
add_library(bimodal_map_pcd OBJECT pcd_export.cc)
target_include_directories(bimodal_map_pcd PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_include_directories(bimodal_map_pcd SYSTEM PRIVATE ${PCL_COMMON_INCLUDE_DIR})
target_compile_definitions(bimodal_map_pcd PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(bimodal_map_pcd PRIVATE
  bimodal::util bimodal::geometry bimodal::geodesy bimodal::camera bimodal_warnings)
target_sources(bimodal_map PRIVATE $<TARGET_OBJECTS:bimodal_map_pcd>)
target_link_libraries(bimodal_map PRIVATE ${PCL_IO_LIBRARY} ${PCL_COMMON_LIBRARY})
