# apps/viewer: the interactive viewer (GLFW + Dear ImGui 1.86) on top of view/ and gl/,
# as a static library the `modelview view` command, its tests and the benchmark link.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MV_IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(MV_VIEWER_EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(glfw3 3.3 REQUIRED)
# Debian's libimgui-dev is a static library; link what `pkg-config --static --libs imgui` says.
execute_process(COMMAND ${PKG_CONFIG_EXECUTABLE} --static --libs imgui OUTPUT_VARIABLE MV_IMGUI_STATIC_LIBS
                OUTPUT_STRIP_TRAILING_WHITESPACE)
separate_arguments(MV_IMGUI_STATIC_LIBS)

add_library(mv_viewer STATIC match_controller.cc recognize_controller.cc viewer_model.cc script.cc picking.cc lod.cc viewer_app.cc)
target_include_directories(mv_viewer PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_include_directories(mv_viewer SYSTEM PRIVATE ${MV_IMGUI_INCLUDE_DIRS})
target_link_libraries(mv_viewer PUBLIC mv_gl mv_view mv_match mv_scene
                      PRIVATE PkgConfig::MV_VIEWER_EPOXY glfw ${MV_IMGUI_STATIC_LIBS} ${CMAKE_DL_LIBS})

modelview_test(viewer_test viewer_model_test.cc script_test.cc picking_test.cc match_controller_test.cc recognize_controller_test.cc
               viewer_app_test.cc LIBS mv_viewer mv_sim mv_gl)
