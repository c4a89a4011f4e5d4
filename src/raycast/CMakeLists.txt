# raycast/: an Embree 3 BVH over triangle meshes (models, terrain, clutter) with
# single-ray and 16-ray packet queries, and pinhole ray bundles.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)

add_library(mv_raycast STATIC ray_scene.cc pinhole_rays.cc)
target_include_directories(mv_raycast PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_raycast PUBLIC mv_geometry mv_model embree TBB::tbb)

modelview_test(raycast_test raycast_test.cc LIBS mv_raycast)
