# predict/: visible model features for a pose (paper §3.3, §6.1.1): silhouette and
# internal edges clipped by ray casting, and surface samples in the range geometry.
add_library(mv_predict STATIC features.cc)
target_include_directories(mv_predict PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_predict PUBLIC mv_raycast mv_sensor mv_model mv_geometry)

modelview_test(predict_test features_test.cc LIBS mv_predict)

# A developer tool: draws the predicted edges of a built-in vehicle over a blank
# colour image (silhouette red, internal green) for looking at.
add_executable(predict_preview predict_preview.cc)
target_link_libraries(predict_preview PRIVATE mv_predict)
