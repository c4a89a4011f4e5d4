find_package(benchmark REQUIRED)
include(${CMAKE_CURRENT_LIST_DIR}/CMakeLists.gl.txt)
include(${CMAKE_CURRENT_LIST_DIR}/CMakeLists.sim.txt)
include(${CMAKE_CURRENT_LIST_DIR}/CMakeLists.predict.txt)
