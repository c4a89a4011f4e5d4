# view/: GPU-free drawables and cameras, and the ModelView displays built from them.
add_library(mv_view STATIC drawables.cc orbit_camera.cc palette.cc displays.cc lidar_displays.cc scene_views.cc)
target_include_directories(mv_view PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_view PUBLIC mv_scene mv_predict mv_fusion mv_raycast mv_sensor mv_model mv_geometry mv_opencv)

modelview_test(view_test drawables_test.cc orbit_camera_test.cc displays_test.cc lidar_displays_test.cc scene_views_test.cc LIBS mv_view)
