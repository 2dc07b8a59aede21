#include "compare/distributed/process_group.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef GRANULAR_HAVE_MPI
#include <mpi.h>
#endif

namespace granular::compare::distributed {
namespace {

// Rank and size variables set by OpenMPI, MPICH/Hydra, PMIx and Slurm's srun (PMI-2).
constexpr const char* kRankVars[] = {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"};
constexpr const char* kSizeVars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"};

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::atomic<bool> skip_finalize{false};

#ifdef GRANULAR_HAVE_MPI
void finalize_at_exit() {
  if (skip_finalize) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}
#endif

}  // namespace

bool launched_by_mpi() {
  for (const char* v : kRankVars)
    if (std::getenv(v)) return true;
  return false;
}

int launcher_size() {
  for (const char* v : kSizeVars)
    if (const char* s = std::getenv(v)) {
      const int n = std::atoi(s);
      if (n > 0) return n;
    }
  return 1;
}

bool built_with_mpi() {
#ifdef GRANULAR_HAVE_MPI
  return true;
#else
  return false;
#endif
}

const ProcessGroup& process_group() {
  static const ProcessGroup group = [] {
    ProcessGroup g;
    g.host = host_name();
    if (!launched_by_mpi()) return g;
#ifdef GRANULAR_HAVE_MPI
    int provided = 0;
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      throw std::runtime_error("MPI_Init_thread failed");
    std::atexit(finalize_at_exit);
    // A lost rank must not abort the others (with `mpirun --enable-recovery` they go on).
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &g.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g.size);
    g.mpi = true;
    return g;
#else
    if (launcher_size() > 1)
      throw std::runtime_error(
          "started by an MPI launcher with " + std::to_string(launcher_size()) +
          " ranks, but this build has no MPI: configure with -DGRANULAR_MPI=ON (needs "
          "libopenmpi-dev), or run without mpirun (--jobs N uses threads)");
    return g;
#endif
  }();
  return group;
}

void on_root_then_share(const std::function<void()>& step) {
  const ProcessGroup& g = process_group();
  std::string error;
  if (g.root()) {
    try {
      step();
    } catch (const std::exception& e) {
      error = e.what();
      if (error.empty()) error = "rank 0 failed";
      if (g.size == 1) throw;
    }
  }
#ifdef GRANULAR_HAVE_MPI
  if (g.size > 1) {
    long n = static_cast<long>(error.size());
    MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    error.resize(static_cast<std::size_t>(n));
    if (n > 0) MPI_Bcast(error.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  }
#endif
  if (!error.empty()) throw std::runtime_error(error);
}

void skip_finalize_at_exit() { skip_finalize = true; }

void abort_job_if_distributed(int code) {
#ifdef GRANULAR_HAVE_MPI
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (!initialised || finalised) return;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

}  // namespace granular::compare::distributed
