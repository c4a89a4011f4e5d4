# match/: coregistration of model pose and sensor alignment (paper §4.3, §8) —
# error terms, local search with a Ceres polish, the search trace.
find_package(Ceres REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(mv_match STATIC hypothesis.cc match_error.cc search.cc trace.cc run_match.cc match_stages.cc image_alignment.cc match_options.cc confidence.cc lidar_fit.cc lidar_scene_fit.cc outline_alignment.cc lidar_detect.cc recognize.cc recognize_scene.cc recognize_frame.cc
            ground_contact.cc flir_from_scene.cc ladar_from_scene.cc silhouette_region.cc visibility_cache.cc)
target_include_directories(mv_match PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_match
  PUBLIC mv_predict mv_raycast mv_scene mv_sensor mv_model mv_geometry mv_opencv TBB::tbb
  PRIVATE Ceres::ceres nlohmann_json::nlohmann_json)

modelview_test(match_test match_test.cc LIBS mv_match mv_sim)
modelview_test(match_options_test match_options_test.cc LIBS mv_match)
modelview_test(lidar_fit_test lidar_fit_test.cc LIBS mv_match)
modelview_test(outline_alignment_test outline_alignment_test.cc LIBS mv_match mv_sim)
modelview_test(lidar_detect_test lidar_detect_test.cc LIBS mv_match mv_sim)
modelview_test(ground_contact_test ground_contact_test.cc LIBS mv_match mv_sim)
modelview_test(flir_from_scene_test flir_from_scene_test.cc LIBS mv_match mv_sim)
modelview_test(ladar_from_scene_test ladar_from_scene_test.cc LIBS mv_match mv_sim)
modelview_test(visibility_cache_test visibility_cache_test.cc LIBS mv_match mv_sim)
modelview_test(recognize_test recognize_test.cc LIBS mv_match mv_sim)
