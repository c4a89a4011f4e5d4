# python/: the `modelview` Python module (docs/python.md), pybind11 (Debian's
# pybind11-dev) over the same layers the command line links. Built by default when
# CMake finds python3-dev and pybind11 (MODELVIEW_PYTHON); its tests are pytest files
# (Debian's python3-pytest, python3-numpy) that ctest runs.
#
# The interpreter is Debian's /usr/bin/python3 unless Python3_EXECUTABLE says otherwise:
# Debian's numpy and pytest are installed for it, not for another python3 on the PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(MODELVIEW_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "MODELVIEW_PYTHON=ON, but python3-dev or pybind11-dev is missing")
  endif()
  message(STATUS "python: no python3-dev or pybind11-dev: the modelview Python module is not built")
  return()
endif()

set(MV_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/modelview)
pybind11_add_module(_modelview MODULE
  src/module.cc src/arrays.cc src/bind_geometry.cc src/bind_scene.cc src/bind_model.cc src/bind_sim.cc
  src/bind_predict.cc src/bind_match.cc src/bind_recognize.cc src/bind_render.cc src/bind_io.cc)
target_include_directories(_modelview PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(_modelview PRIVATE mv_cli mv_render mv_gl mv_view mv_match mv_sim mv_io mv_scene mv_fusion mv_opencv)
set_target_properties(_modelview PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MV_PY_PACKAGE})

# The pure-Python part of the package and its type stubs, beside the extension.
set(MV_PY_FILES __init__.py _modelview.pyi py.typed batch.py)
foreach(f ${MV_PY_FILES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/modelview/${f} ${MV_PY_PACKAGE}/${f} COPYONLY)
endforeach()

# One ctest entry per test file, so ctest -j runs them side by side. Under the sanitizer
# build the interpreter is not instrumented: the ASan and UBSan runtimes are preloaded
# for it, and leak detection is off (CPython keeps its interned objects to the end);
# memory errors in ModelView's code still abort.
set(MV_PY_LAUNCH ${Python3_EXECUTABLE})
if(MODELVIEW_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE MV_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE MV_LIBUBSAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(MV_PY_LAUNCH sh -c "LD_PRELOAD='${MV_LIBASAN} ${MV_LIBUBSAN}' ASAN_OPTIONS=\"$ASAN_OPTIONS:detect_leaks=0\" exec ${Python3_EXECUTABLE} \"$@\"" python)
endif()
file(GLOB MV_PY_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
foreach(test_file ${MV_PY_TESTS})
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python.${test_name}
           COMMAND ${MV_PY_LAUNCH} -m pytest -q -p no:cacheprovider ${test_file})
  set_tests_properties(python.${test_name} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1" TIMEOUT 900)
endforeach()
