find_package(assimp REQUIRED)
find_package(meshoptimizer REQUIRED)  # libmeshoptimizer-dev: model/reduce.cc

add_library(mv_model STATIC model.cc brep.cc builtin.cc import.cc mesh_preflight.cc ply_structure.cc reduce.cc)
target_include_directories(mv_model PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_model PUBLIC mv_geometry PRIVATE assimp::assimp meshoptimizer::meshoptimizer)

modelview_test(model_test brep_test.cc builtin_test.cc import_test.cc mesh_preflight_test.cc reduce_test.cc LIBS mv_model)
