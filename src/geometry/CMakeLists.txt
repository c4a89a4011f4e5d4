add_library(mv_geometry STATIC error.cc file_io.cc rigid3.cc pinhole.cc range_projection.cc fort_carson.cc spinning_lidar.cc unordered_points.cc sensor_model.cc)
target_include_directories(mv_geometry PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_geometry PUBLIC Eigen3::Eigen)

modelview_test(geometry_test rigid3_test.cc pinhole_test.cc range_projection_test.cc file_io_test.cc spinning_lidar_test.cc sensor_model_test.cc LIBS mv_geometry)
