# io/: recordings users have into ModelView's types: point clouds (PCD, KITTI and
# nuScenes sweeps) and the KITTI benchmark's calibration and labels (docs/recordings.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZF REQUIRED IMPORTED_TARGET liblzf)  # liblzf-dev: PCD binary_compressed

add_library(mv_io STATIC point_cloud_io.cc kitti.cc)
target_include_directories(mv_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_io PUBLIC mv_scene mv_sensor mv_geometry PRIVATE PkgConfig::LZF)

modelview_test(io_test point_cloud_io_test.cc kitti_test.cc LIBS mv_io PkgConfig::LZF)
