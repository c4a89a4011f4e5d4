find_package(PkgConfig REQUIRED)
pkg_check_modules(LZF REQUIRED IMPORTED_TARGET liblzf)  # liblzf-dev: PCD binary_compressed

add_library(mv_sensor STATIC rig.cc image.cc image_header.cc range_image.cc posed_model.cc point_cloud.cc point_cloud_io.cc)
target_include_directories(mv_sensor PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_sensor PUBLIC mv_model mv_geometry mv_opencv PRIVATE PkgConfig::LZF)

modelview_test(sensor_test rig_test.cc image_test.cc range_image_test.cc posed_model_test.cc point_cloud_test.cc point_cloud_io_test.cc LIBS mv_sensor PkgConfig::LZF)
