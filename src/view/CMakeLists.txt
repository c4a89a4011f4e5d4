# view/: GPU-free drawables and cameras. OpenCV core (cv::Mat images).
add_library(mv_view STATIC drawables.cc orbit_camera.cc)
target_include_directories(mv_view PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_view PUBLIC mv_geometry mv_opencv)

modelview_test(view_test drawables_test.cc orbit_camera_test.cc LIBS mv_view)
