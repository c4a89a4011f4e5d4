add_executable(modelview modelview_main.cc)
target_link_libraries(modelview PRIVATE mv_geometry)
