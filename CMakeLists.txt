cmake_minimum_required(VERSION 3.22)
project(ModelView LANGUAGES CXX)

# ModelView: multisensor model-based recognition and its visualization.
# One static library per layer (docs/architecture in ../DESIGN.md); data flows
# down the list in src/CMakeLists.txt, a layer links only the layers above it.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(MODELVIEW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MODELVIEW_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(MODELVIEW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)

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
function(modelview_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MODELVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MODELVIEW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "MODELVIEW_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
endfunction()

add_subdirectory(src)
add_subdirectory(apps)
if(MODELVIEW_BENCH)
  add_subdirectory(bench)
endif()
