#pragma once
// The MPI runtime of the FE programs (private header; the public side is gearvib/fem/mpi.hpp):
// PETSc and SLEPc started once, the ranks of the run, and rank 0's commands to the other ranks.
// A command is one broadcast message (Command, its fields listed once in command_fields());
// the collective PETSc calls that follow it are the SLEPc solver's (slepc_eigensolver.cpp).
#include <type_traits>
#include <vector>

#include <mpi.h>

namespace gearvib::fem {

/// SlepcInitialize once per process (it starts MPI when nobody has), with PETSc's signal
/// handlers left out and its errors returned, not printed.
void initialize_petsc();
/// The communicator of the FE solves: PETSc's world under mpirun with more than one rank, else
/// this process alone.
MPI_Comm solve_communicator();
/// This process's rank in the run (0 without mpirun).
int mpi_rank();

/// What rank 0 asks the other ranks to do next.
enum class CommandKind : int {
  assemble = 1, factor, eigenpairs, solve, residual_sums, times, gather, destroy, fit, peak_memory,
  reorder_modes, mode_extremes, gather_modes, drop_modes,  // the kept modes (rank_modes.hpp)
  write_piece,  // each rank's piece of the mode fields (write_fem.hpp's write_vtu() of a .pvtu)
  distribute,   // each rank's part of the mesh, its DoFs and ties (rank_dofs.hpp)
  scatter_modes, gather_fields,  // modes solved on rank 0 kept on the ranks; the fields on the whole mesh
  fit_operator,  // the fit operator of the calibration (body_fit.hpp)
  stop
};

/// One command and its numbers; the fields a kind does not use stay 0.
struct Command {
  CommandKind kind = CommandKind::stop;
  int columns = 0;     ///< solve, residual_sums, times: the columns of the block; fit, scatter_modes, gather_fields: the modes; mode_extremes: the first reference row
  int which = 0;       ///< times, gather: 0 = K, 1 = M; residual_sums: 1 = of the modes kept on the ranks
  int nev = 0;         ///< eigenpairs: the eigenvalues asked for; fit: 1 = each rank keeps its piece of the mode fields
  int ncv = 0;         ///< eigenpairs: the basis vectors
  int n_rigid = 0;     ///< eigenpairs: the rigid-body vectors deflated
  int status = 0;      ///< stop: the exit status the workers return
  double value = 0;    ///< assemble: the shift σ; eigenpairs: the convergence tolerance
};

/// The fields of a command, in the one order in which they are sent and received
/// (mpi_messages.hpp's archives).
template <typename Archive, typename C>
void command_fields(Archive& a, C& c) {
  int kind = static_cast<int>(c.kind);
  a.value(kind);
  if constexpr (!std::is_const_v<C>) c.kind = static_cast<CommandKind>(kind);
  a.value(c.columns), a.value(c.which), a.value(c.nev), a.value(c.ncv), a.value(c.n_rigid), a.value(c.status);
  a.value(c.value);
}

/// Every rank's peak resident memory (MB, getrusage), in rank order on rank 0; on one process its
/// own. On rank 0 it asks the other ranks, which call it in turn (and get nothing back).
/// Collective under mpirun.
std::vector<double> gather_peak_rss_mb();
/// On rank 0: sends `command` to every other rank (nothing on one process).
void broadcast_command(const Command& command);
/// On a worker rank: runs one command other than stop (defined with the SLEPc solver).
void run_worker_command(const Command& command);

}  // namespace gearvib::fem
