find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)

# What the command line and the benchmarks share: command-line checks and the match
# options file.
add_library(mv_cli STATIC cli_checks.cc match_options_file.cc)
target_include_directories(mv_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mv_cli PUBLIC mv_match CLI11::CLI11 PRIVATE yaml-cpp)

# The rendering steps `render`, `demo` and the Python module share (apps/render_common.h).
add_library(mv_render STATIC render_common.cc)
target_include_directories(mv_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mv_render PUBLIC mv_gl mv_view)

# The `modelview` command line: one file per subcommand (apps/commands.h).
add_executable(modelview modelview_main.cc cmd_info.cc cmd_demo.cc cmd_render.cc cmd_simulate.cc cmd_match.cc cmd_view.cc cmd_import.cc cmd_recognize.cc cmd_batch.cc)
target_include_directories(modelview PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(modelview PRIVATE mv_cli mv_render mv_gl mv_view mv_match mv_sim mv_io mv_scene CLI11::CLI11 yaml-cpp)
target_link_libraries(modelview PRIVATE mv_viewer)  # `modelview view` (apps/viewer)
add_subdirectory(viewer)
target_link_libraries(modelview PRIVATE mv_batch)  # `modelview batch` (apps/batch)
add_subdirectory(batch)

# Runs the built executable as a user would.
modelview_test(modelview_cli_test modelview_cli_test.cc LIBS mv_sensor)
target_compile_definitions(modelview_cli_test PRIVATE MODELVIEW_EXE="$<TARGET_FILE:modelview>")
target_include_directories(modelview_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(modelview_cli_test modelview)

modelview_test(simulate_render_cli_test simulate_render_cli_test.cc LIBS mv_scene mv_sensor)
target_compile_definitions(simulate_render_cli_test PRIVATE MODELVIEW_EXE="$<TARGET_FILE:modelview>")
add_dependencies(simulate_render_cli_test modelview)
target_include_directories(simulate_render_cli_test PRIVATE ${PROJECT_SOURCE_DIR})

# The displays rendered headless and checked pixel by pixel.
modelview_test(rendered_views_test rendered_views_test.cc LIBS mv_gl mv_view mv_sim mv_io)

# Hostile input through the command line (issue 11).
modelview_test(hostile_input_cli_test hostile_input_cli_test.cc LIBS mv_sensor)
target_compile_definitions(hostile_input_cli_test PRIVATE MODELVIEW_EXE="$<TARGET_FILE:modelview>")
target_include_directories(hostile_input_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(hostile_input_cli_test modelview)

# Real processes killed at random moments (issue 11).
modelview_test(kill_cli_test kill_cli_test.cc LIBS mv_match mv_scene)
target_compile_definitions(kill_cli_test PRIVATE MODELVIEW_EXE="$<TARGET_FILE:modelview>")
target_include_directories(kill_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(kill_cli_test modelview)

# `modelview batch` run, killed and rerun; under mpirun; its report in Chromium (issue 17).
modelview_test(batch_cli_test batch_cli_test.cc LIBS mv_sensor)
target_compile_definitions(batch_cli_test PRIVATE MODELVIEW_EXE="$<TARGET_FILE:modelview>")
target_include_directories(batch_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(batch_cli_test modelview)
