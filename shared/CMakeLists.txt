# Lower layers, each its own library; listed bottom-up, linking only downward.
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(geodesy)
add_subdirectory(camera)
add_subdirectory(tables)
add_subdirectory(estimators)
add_subdirectory(map)
add_subdirectory(radio)
