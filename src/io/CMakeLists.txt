# io/: recordings users have into scenes: the KITTI benchmark's calibration and labels
# (docs/recordings.md). Point clouds themselves are read in sensor/ (point_cloud_io.h),
# like images and range images, so scenes can load them.
add_library(mv_io STATIC kitti.cc kitti_scene.cc nuscenes_scene.cc opencalib_scene.cc ms2_scene.cc box_models.cc frames.cc)
target_include_directories(mv_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
find_package(nlohmann_json REQUIRED)
target_link_libraries(mv_io PUBLIC mv_scene mv_sensor mv_geometry PRIVATE nlohmann_json::nlohmann_json)

modelview_test(io_test kitti_test.cc kitti_scene_test.cc nuscenes_scene_test.cc opencalib_scene_test.cc ms2_scene_test.cc LIBS mv_io mv_fusion nlohmann_json::nlohmann_json)
