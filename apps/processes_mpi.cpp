// Processes over MPI (Open MPI 4.1 on Debian): the trainer's collectives
// mapped onto MPI_Allgatherv, MPI_Sendrecv and MPI_Allreduce on
// MPI_COMM_WORLD.
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <string>
#include <vector>

#include "processes.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel::cli {
namespace {

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(rc, text, &length);
    throw IoError("MPI_COMM_WORLD", std::string(what) + " failed: " + std::string(text, length));
  }
}

// MPI counts are int: long vectors go in pieces.
constexpr std::ptrdiff_t kPiece = INT_MAX / 2;

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void all_gather(const float* mine, const std::vector<int>& counts, float* all) override {
    SPATIALREL_CHECK(static_cast<int>(counts.size()) == size_, "one count per rank");
    std::vector<int> displacements(counts.size());
    long long at = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      SPATIALREL_CHECK(at <= INT_MAX, "all_gather of more than INT_MAX values");
      displacements[r] = static_cast<int>(at);
      at += counts[r];
    }
    check(MPI_Allgatherv(mine, counts[static_cast<std::size_t>(rank_)], MPI_FLOAT, all,
                         counts.data(), displacements.data(), MPI_FLOAT, MPI_COMM_WORLD),
          "MPI_Allgatherv");
  }

  void exchange(int partner, const float* send, float* receive, std::ptrdiff_t count) override {
    for (std::ptrdiff_t at = 0; at < count; at += kPiece) {
      const int n = static_cast<int>(std::min(kPiece, count - at));
      check(MPI_Sendrecv(send + at, n, MPI_FLOAT, partner, 0, receive + at, n, MPI_FLOAT, partner,
                         0, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
            "MPI_Sendrecv");
    }
  }

  void all_sum(float* values, std::ptrdiff_t count) override {
    for (std::ptrdiff_t at = 0; at < count; at += kPiece) {
      const int n = static_cast<int>(std::min(kPiece, count - at));
      check(MPI_Allreduce(MPI_IN_PLACE, values + at, n, MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD),
            "MPI_Allreduce");
    }
  }

 private:
  int rank_, size_;
};

// Whether a launcher (mpirun, mpiexec, srun) started this process as a rank:
// Open MPI sets OMPI_COMM_WORLD_SIZE, PMIx launchers PMIX_RANK, MPICH's
// Hydra and Slurm PMI_RANK. Without one, the tool runs as one process and
// skips MPI_Init, whose singleton start-up costs about 0.4 s here.
bool launched_as_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace

Processes::Processes(int* argc, char*** argv) {
  initialized_ = launched_as_rank();
  if (!initialized_) return;
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    throw IoError("MPI_COMM_WORLD", "MPI_Init_thread failed");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &local_size_);
  MPI_Comm_free(&node);
  if (size_ > 1) communicator_ = std::make_unique<MpiCommunicator>(rank_, size_);
}

Processes::~Processes() {
  communicator_.reset();
  if (initialized_) MPI_Finalize();
}

const char* Processes::backend() const { return initialized_ ? "MPI" : "not under mpirun"; }

void Processes::abort(int status) {
  if (initialized_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);
}

}  // namespace spatialrel::cli
