# gl/: the OpenGL 3.3 core renderer for view/ drawables; headless (EGL via libepoxy) and
# windowed (GLFW) contexts.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(glfw3 3.3 REQUIRED)

add_library(mv_gl STATIC context.cc renderer.cc png_export.cc)
target_include_directories(mv_gl PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_gl PUBLIC mv_view mv_opencv PRIVATE PkgConfig::EPOXY glfw ${CMAKE_DL_LIBS})

modelview_test(gl_test gl_test.cc LIBS mv_gl PkgConfig::EPOXY)
