cmake_minimum_required(VERSION 3.22)
project(ModelView LANGUAGES CXX)

# ModelView: multisensor model-based recognition and its visualization.
# One static library per layer (docs/architecture in ../DESIGN.md); data flows
# down the list in src/CMakeLists.txt, a layer links only the layers above it.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code in every layer: the Python module (python/) is a shared
# object that links the layers' static libraries.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(MODELVIEW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MODELVIEW_BENCH "Build the benchmarks" ON)
# The Python module (python/, docs/python.md): AUTO builds it when python3-dev and
# pybind11-dev are found, ON requires them, OFF skips it.
set(MODELVIEW_PYTHON AUTO CACHE STRING "Build the modelview Python module: AUTO, ON or OFF")
# The libFuzzer harnesses of fuzz/ (docs/fuzzing.md; scripts/fuzz.sh builds them in
# build-fuzz/). Clang only; every layer is instrumented for libFuzzer and built with
# ASan + UBSan; no tests, benchmarks, GL layer or apps are built in this mode.
option(MODELVIEW_FUZZ "Build the libFuzzer harnesses (clang; ASan + UBSan; no tests, GL or apps)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(MODELVIEW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MODELVIEW_FUZZ=ON needs clang (libFuzzer), but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). Configure a fresh build folder with "
                        "CC=clang CXX=clang++ cmake -S . -B build-fuzz -DMODELVIEW_FUZZ=ON, or run scripts/fuzz.sh.")
  endif()
  set(MODELVIEW_BENCH OFF)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)  # the harnesses add -fsanitize=fuzzer (fuzz/CMakeLists.txt)
elseif(MODELVIEW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(NOT MODELVIEW_FUZZ)
  find_package(GTest REQUIRED)
endif()

# OpenCV (core, imgproc, imgcodecs only). Debian's per-component -dev packages ship
# no OpenCVConfig.cmake, so the headers and libraries are found directly and
# offered as one target, mv_opencv.
find_path(MV_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(mv_opencv INTERFACE)
target_include_directories(mv_opencv SYSTEM INTERFACE ${MV_OPENCV_INCLUDE_DIR})
foreach(component imgcodecs imgproc core)
  find_library(MV_OPENCV_${component}_LIBRARY opencv_${component} REQUIRED)
  target_link_libraries(mv_opencv INTERFACE ${MV_OPENCV_${component}_LIBRARY})
endforeach()

enable_testing()
include(GoogleTest)

# modelview_test(<name> <sources...> LIBS <libs...>): one gtest binary per layer.
# Builds nothing in a MODELVIEW_FUZZ build.
function(modelview_test name)
  if(MODELVIEW_FUZZ)
    return()
  endif()
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # testing/
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MODELVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MODELVIEW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "MODELVIEW_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endfunction()

add_subdirectory(src)
if(MODELVIEW_FUZZ)
  # The developer tools of src/ are not harnesses: only `all` would build them.
  set_target_properties(predict_preview sim_preview PROPERTIES EXCLUDE_FROM_ALL ON)
  add_subdirectory(fuzz)
else()
  add_subdirectory(apps)
  if(NOT MODELVIEW_PYTHON STREQUAL "OFF")
    add_subdirectory(python)
  endif()
endif()
if(MODELVIEW_BENCH)
  add_subdirectory(bench)
endif()
