// The processes of one run of a tool: the ranks of an MPI job when the
// tools were built with MPI (CMake option SPATIALREL_MPI, processes_mpi.cpp)
// and started by mpirun, otherwise one process (processes_single.cpp). Only
// the tools know about MPI; the library sees a spatialrel::Communicator.
#pragma once

#include <memory>
#include <string>

#include "spatialrel/training.hpp"

namespace spatialrel::cli {

class Processes {
 public:
  // Initialises MPI (MPI_Init_thread, funnelled: only the main thread
  // calls MPI) when built with it and started by an MPI launcher; a tool
  // started without one is one process and does not initialise MPI.
  Processes(int* argc, char*** argv);
  ~Processes();  // MPI_Finalize
  Processes(const Processes&) = delete;
  Processes& operator=(const Processes&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ranks of this job on this machine (for the default thread count).
  int local_size() const { return local_size_; }
  // "MPI", "not under mpirun" or "built without MPI".
  const char* backend() const;
  // The trainer's communicator; null for a single process.
  Communicator* communicator() { return communicator_.get(); }
  // Ends every rank of the job with `status` (MPI_Abort): a failure on one
  // rank would otherwise leave the others waiting in a collective call.
  [[noreturn]] void abort(int status);

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
  bool initialized_ = false;  // MPI_Init was called
  std::unique_ptr<Communicator> communicator_;
};

}  // namespace spatialrel::cli
