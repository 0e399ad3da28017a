#pragma once
// MPI runs of the FE programs: `mpirun -np K gearvib fem|compare|convergence …`. Rank 0 runs the
// program (Gmsh, assembly, the Lanczos iteration, outputs); every rank holds a block of the rows
// of K and M and takes part in the MUMPS factorization of K − σM and in every solve with it,
// whichever eigensolver drives them (and in SLEPc's vector operations when it is SLEPc's).
// Without mpirun nothing here starts MPI.

namespace gearvib::fem {

/// Under mpirun with more than one rank (OpenMPI's OMPI_COMM_WORLD_SIZE, or PMI_SIZE /
/// PMIX_SIZE): starts MPI, PETSc and SLEPc and returns this process's rank. Returns 0 and
/// starts nothing otherwise.
int start_mpi_if_launched();
/// The ranks the FE solves run on: the MPI run's size after start_mpi_if_launched(), else 1.
int mpi_ranks();
/// On rank 0: tells the other ranks to exit with `status` (once; also done at exit, with 1,
/// when the program ends without calling it).
void stop_mpi_workers(int status);
/// On the other ranks: takes part in rank 0's solves until it stops them; returns the exit
/// status rank 0 sent.
int serve_mpi_workers();

}  // namespace gearvib::fem
