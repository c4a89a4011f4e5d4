# fuzz/: one libFuzzer harness per reader (docs/fuzzing.md). Built only with
# -DMODELVIEW_FUZZ=ON (clang; the top-level CMakeLists.txt instruments every layer with
# -fsanitize=fuzzer-no-link,address,undefined). scripts/fuzz.sh builds and runs them all.

# modelview_fuzzer(<name> <source> LIBS <libs...> [DEFS <definitions...>] [SOURCES <more...>]):
# the executable fuzz_<name>, linked with libFuzzer's main.
set(MODELVIEW_FUZZERS "")
function(modelview_fuzzer name source)
  cmake_parse_arguments(F "" "" "LIBS;DEFS;SOURCES" ${ARGN})
  add_executable(fuzz_${name} ${source} ${F_SOURCES})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_compile_definitions(fuzz_${name} PRIVATE ${F_DEFS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(MODELVIEW_FUZZERS ${MODELVIEW_FUZZERS} fuzz_${name} PARENT_SCOPE)
endfunction()

modelview_fuzzer(scene fuzz_scene.cc LIBS mv_scene)
modelview_fuzzer(image fuzz_image.cc LIBS mv_sensor)
modelview_fuzzer(range_image fuzz_range_image.cc LIBS mv_sensor)
# One harness per mesh format: the same source, told which extension to give the file
# (assimp picks its importer by extension first).
foreach(ext obj ply stl off gltf glb)
  modelview_fuzzer(model_${ext} fuzz_model.cc LIBS mv_model DEFS MV_FUZZ_EXT=".${ext}")
endforeach()
modelview_fuzzer(brep fuzz_brep.cc LIBS mv_model)
modelview_fuzzer(palette fuzz_palette.cc LIBS mv_view)
modelview_fuzzer(trace fuzz_trace.cc LIBS mv_match mv_scene)
modelview_fuzzer(brlcad_asc fuzz_brlcad_asc.cc LIBS mv_cad)
modelview_fuzzer(csg_cache fuzz_csg_cache.cc LIBS mv_cad)
modelview_fuzzer(point_cloud fuzz_point_cloud.cc LIBS mv_sensor)
modelview_fuzzer(kitti fuzz_kitti.cc LIBS mv_io)
modelview_fuzzer(ms2 fuzz_ms2.cc LIBS mv_io)
modelview_fuzzer(nuscenes fuzz_nuscenes.cc LIBS mv_io)
modelview_fuzzer(opencalib fuzz_opencalib.cc LIBS mv_io)
# The viewer's script parser needs only geometry/error.h, so it is compiled in directly
# rather than linking mv_viewer (OpenGL, GLFW, Dear ImGui; not built in this mode).
modelview_fuzzer(script fuzz_script.cc SOURCES ${PROJECT_SOURCE_DIR}/apps/viewer/script.cc LIBS mv_geometry)

# The match options file reader is the front end's (apps/), compiled in the same way.
find_package(yaml-cpp REQUIRED)
modelview_fuzzer(match_options fuzz_match_options.cc SOURCES ${PROJECT_SOURCE_DIR}/apps/match_options_file.cc
                 LIBS mv_match yaml-cpp)

# The batch's readers (apps/batch), compiled in the same way.
find_package(nlohmann_json REQUIRED)
modelview_fuzzer(batch fuzz_batch.cc SOURCES ${PROJECT_SOURCE_DIR}/apps/batch/journal.cc ${PROJECT_SOURCE_DIR}/apps/batch/dataset.cc
                 LIBS mv_geometry nlohmann_json::nlohmann_json)

# `cmake --build build-fuzz --target fuzzers` builds every harness and nothing else.
add_custom_target(fuzzers DEPENDS ${MODELVIEW_FUZZERS})
