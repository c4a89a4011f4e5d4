// batch --mpi without MPI: built when CMake finds no MPI (libopenmpi-dev).
#include "apps/batch/mpi_batch.h"

#include "geometry/error.h"

namespace mv::batch {

MpiSession::MpiSession(bool use) {
  if (use) throw InputError("<command line>", "--mpi", "this modelview was built without MPI (install libopenmpi-dev and rebuild)");
}
MpiSession::~MpiSession() = default;
void MpiSession::abort_with_error(const std::string&) {}

BatchProgress run_batch_coordinator(MpiSession&, const std::vector<DatasetFrame>&, const std::vector<std::size_t>&, const BatchOptions&,
                                    const BatchLibrary*, Journal&, int, const ProgressSink&, const TimingSink&) {
  throw InputError("<command line>", "--mpi", "this modelview was built without MPI");
}
void run_batch_worker(MpiSession&, const std::vector<DatasetFrame>&, const BatchOptions&, const BatchLibrary*, int) {
  throw InputError("<command line>", "--mpi", "this modelview was built without MPI");
}

}  // namespace mv::batch
