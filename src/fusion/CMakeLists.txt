add_library(mv_fusion STATIC pixel_mapping.cc hsv_fusion.cc range_texture.cc face_texture.cc)
target_include_directories(mv_fusion PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_fusion PUBLIC mv_sensor mv_geometry mv_opencv)

modelview_test(fusion_test pixel_mapping_test.cc hsv_fusion_test.cc range_texture_test.cc face_texture_test.cc
               LIBS mv_fusion)
