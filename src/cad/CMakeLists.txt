# cad/: CAD readers beyond assimp's meshes. BRL-CAD's ASCII databases (.asc): the
# reader (v4 and v5 dumps), its primitives tessellated, its CSG trees evaluated with
# CGAL into the BREP of model/ (docs/brlcad.md).
find_package(CGAL REQUIRED)  # libcgal-dev: CSG booleans (csg.cc)
find_package(TBB REQUIRED)

add_library(mv_cad STATIC
  brlcad_asc.cc brlcad_asc_v4.cc brlcad_asc_v5.cc  # the reader
  primitives.cc primitives_curved.cc               # tessellation
  csg_expand.cc csg_tubes.cc csg_workers.cc csg.cc # boolean evaluation
  csg_cache.cc                                     # evaluated regions kept on disk
  brlcad_model.cc)                                 # databases as models
target_include_directories(mv_cad PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_cad PUBLIC mv_model PRIVATE CGAL::CGAL TBB::tbb)
# CGAL's assertions on in csg.cc even in release builds: a configuration corefinement
# cannot handle then throws (caught: the boolean counts as failed, its operands kept)
# instead of crashing.
set_source_files_properties(csg.cc PROPERTIES COMPILE_DEFINITIONS CGAL_DEBUG)

modelview_test(cad_test brlcad_asc_test.cc primitives_test.cc csg_test.cc csg_workers_test.cc csg_cache_test.cc brlcad_model_test.cc LIBS mv_cad)
