# sim/: sensor simulation — terrain, clutter, sky, sun; colour, thermal and range
# synthesis with noise; frame directories with ground truth (paper abstract, §3.1-3.2).
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(mv_sim STATIC sun.cc terrain.cc clutter.cc options.cc world.cc render.cc simulate.cc frame_directory.cc lidar.cc kitti_frame.cc)
target_include_directories(mv_sim PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_sim PUBLIC mv_io mv_scene mv_raycast mv_sensor mv_model mv_geometry mv_opencv TBB::tbb
                      PRIVATE nlohmann_json::nlohmann_json)

# No errno from sqrt and log (a check and a fallback call at every use) and no FP-trap
# semantics: bit-for-bit the same results from shorter hot loops.
target_compile_options(mv_sim PRIVATE -fno-math-errno -fno-trapping-math)

modelview_test(sim_test sim_test.cc frame_directory_test.cc kitti_sim_test.cc LIBS mv_sim nlohmann_json::nlohmann_json)

# A developer tool: renders one frame per built-in vehicle as viewable PNGs.
add_executable(sim_preview sim_preview.cc)
target_link_libraries(sim_preview PRIVATE mv_sim)
