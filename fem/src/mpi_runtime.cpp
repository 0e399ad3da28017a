// The MPI runtime of the FE programs (mpi_runtime.hpp, gearvib/fem/mpi.hpp).
#include "mpi_runtime.hpp"

#include "gearvib/fem/mpi.hpp"
#include "gearvib/fem/solution.hpp"
#include "mpi_messages.hpp"

#include <sched.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <slepcsys.h>

namespace gearvib::fem {

namespace {

int g_ranks = 1;  // ranks of the MPI run whose rank 0 this process is (1: solves stay on this process)
int g_rank = 0;
bool g_workers_stopped = false;

/// How many integers and reals a packed command holds (it has no arrays, so every command the same).
std::pair<std::size_t, std::size_t> command_size() {
  Pack p;
  const Command c;
  command_fields(p, c);
  return {p.ints.size(), p.reals.size()};
}

/// Waits for non-blocking collective calls; a worker sleeps between tests, since a blocking
/// MPI_Bcast spins its core, which rank 0's two-thread meshing, assembly and fit need.
void wait_all(MPI_Request* requests, int count, bool sleep_while_waiting) {
  int done = 0;
  MPI_Testall(count, requests, &done, MPI_STATUSES_IGNORE);
  while (!done) {
    if (sleep_while_waiting) std::this_thread::sleep_for(std::chrono::microseconds(500));
    MPI_Testall(count, requests, &done, MPI_STATUSES_IGNORE);
  }
}

/// The command from rank 0, on every rank: `ints` and `reals` sized by command_size().
void exchange(std::vector<int>& ints, std::vector<double>& reals, bool sleep_while_waiting) {
  MPI_Request requests[2] = {MPI_REQUEST_NULL, MPI_REQUEST_NULL};
  MPI_Ibcast(ints.data(), static_cast<int>(ints.size()), MPI_INT, 0, PETSC_COMM_WORLD, &requests[0]);
  MPI_Ibcast(reals.data(), static_cast<int>(reals.size()), MPI_DOUBLE, 0, PETSC_COMM_WORLD, &requests[1]);
  wait_all(requests, 2, sleep_while_waiting);
}

Command receive_command() {
  const auto [n_ints, n_reals] = command_size();
  std::vector<int> ints(n_ints);
  std::vector<double> reals(n_reals);
  exchange(ints, reals, true);
  Unpack message(std::move(ints), std::move(reals));
  Command c;
  command_fields(message, c);
  return c;
}

}  // namespace

void initialize_petsc() {
  static std::once_flag once;
  std::call_once(once, [] {
    PetscBool started = PETSC_FALSE;
    SlepcInitialized(&started);
    if (started) return;
    static char name[] = "gearvib", no_handler[] = "-no_signal_handler";
    static char* args[] = {name, no_handler, nullptr};
    static int argc = 2;
    static char** argv = args;
    const PetscErrorCode code = SlepcInitialize(&argc, &argv, nullptr, nullptr);
    if (code != 0) throw std::runtime_error("SLEPc could not be initialized: PETSc error " + std::to_string(static_cast<int>(code)));
    PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
    std::atexit([] { SlepcFinalize(); });
  });
}

MPI_Comm solve_communicator() { return g_ranks > 1 ? PETSC_COMM_WORLD : PETSC_COMM_SELF; }

int mpi_ranks() { return g_ranks; }

int mpi_rank() { return g_rank; }

void broadcast_command(const Command& command) {
  if (g_ranks <= 1) return;
  Pack message;
  command_fields(message, command);
  exchange(message.ints, message.reals, false);
}

int start_mpi_if_launched() {
  const char* size = nullptr;
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (!size) size = std::getenv(name);
  if (!size || std::atoi(size) <= 1) return 0;
  // mpirun binds each of 2 ranks to one core by default; rank 0's meshing, assembly and fit
  // run on threads, and a waiting rank sleeps, so every rank may use every core it is allowed
  cpu_set_t all;
  CPU_ZERO(&all);
  for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
  sched_setaffinity(0, sizeof all, &all);  // the kernel keeps the cpuset's part of it
  initialize_petsc();
  MPI_Comm_size(PETSC_COMM_WORLD, &g_ranks);
  MPI_Comm_rank(PETSC_COMM_WORLD, &g_rank);
  if (g_rank == 0 && g_ranks > 1) std::atexit([] { stop_mpi_workers(1); });  // an exit that did not stop them
  return g_rank;
}

void stop_mpi_workers(int status) {
  if (g_ranks <= 1 || g_workers_stopped) return;
  g_workers_stopped = true;
  Command stop;
  stop.kind = CommandKind::stop;
  stop.status = status;
  broadcast_command(stop);
}

std::vector<double> gather_peak_rss_mb() {
  const double mine = peak_rss_mb();
  if (g_ranks <= 1) return {mine};
  std::vector<double> all(g_rank == 0 ? static_cast<std::size_t>(g_ranks) : 0);
  if (g_rank == 0) {
    Command ask;
    ask.kind = CommandKind::peak_memory;
    broadcast_command(ask);
  }
  MPI_Gather(&mine, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  return all;
}

int serve_mpi_workers() {
  for (;;) {
    const Command command = receive_command();
    if (command.kind == CommandKind::stop) return command.status;
    if (command.kind < CommandKind::assemble || command.kind > CommandKind::stop) return 1;
    try {
      run_worker_command(command);
    } catch (const std::runtime_error&) {
      // rank 0 met the same failure in the same collective call and reports it
    }
  }
}

}  // namespace gearvib::fem
