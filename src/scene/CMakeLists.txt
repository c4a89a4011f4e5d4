find_package(yaml-cpp REQUIRED)

add_library(mv_scene STATIC scene.cc)
target_include_directories(mv_scene PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_scene PUBLIC mv_sensor mv_cad mv_model mv_geometry PRIVATE yaml-cpp)

modelview_test(scene_test scene_test.cc LIBS mv_scene)
