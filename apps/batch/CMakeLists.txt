# apps/batch: `modelview batch` over data sets (docs/batch.md) as a static library the
# command, its tests and the benchmark link: the data set, the journal, the runner on
# every core (oneTBB) and across MPI ranks (OpenMPI, when CMake finds it), the result
# files and the report.
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(MPI COMPONENTS CXX QUIET)

set(MV_BATCH_SOURCES dataset.cc journal.cc frame_task.cc batch_runner.cc frame_pool.cc results.cc plots.cc report.cc)
if(MPI_CXX_FOUND)
  list(APPEND MV_BATCH_SOURCES mpi_batch.cc)
else()
  list(APPEND MV_BATCH_SOURCES mpi_batch_none.cc)
  message(STATUS "batch: no MPI found (libopenmpi-dev): `modelview batch --mpi` is refused")
endif()
add_library(mv_batch STATIC ${MV_BATCH_SOURCES})
target_include_directories(mv_batch PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mv_batch PUBLIC mv_match mv_scene nlohmann_json::nlohmann_json TBB::tbb PRIVATE mv_view mv_gl mv_opencv)
if(MPI_CXX_FOUND)
  target_link_libraries(mv_batch PRIVATE MPI::MPI_CXX)
  target_compile_definitions(mv_batch PUBLIC MV_HAVE_MPI=1)
endif()

modelview_test(batch_test batch_test.cc LIBS mv_batch mv_sim)
