// SLEPc Krylov–Schur + MUMPS Cholesky, on one process or on the ranks of an MPI run (see
// slepc_eigensolver.hpp).
//
// Under MPI, rank 0 runs the program (mesh, assembly, outputs) and holds the whole K and M. The
// PETSc copies of K and M, and every Krylov vector, are split over the ranks by contiguous,
// rank-ascending blocks of rows (Rows; the reference coordinates, numbered last, fall on the
// last rank): rank 0 scatters each rank's rows when the solver is built, the deflation vectors
// and right-hand sides before they are used, and gathers the eigenvectors and solutions. So
// SLEPc's orthogonalization and products with M run on every rank, as MUMPS's factorization and
// solves do. The other ranks wait in serve_mpi_workers() for rank 0's commands: each operation
// below is one broadcast command followed by the same PETSc calls on every rank (Impl's members).
#include "slepc_eigensolver.hpp"

#include "gearvib/fem/mpi.hpp"

#include <sched.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <petscksp.h>
#include <slepceps.h>

namespace gearvib::fem {

namespace {

/// A PETSc call that failed, as an exception with PETSc's own text.
[[noreturn]] void fail(PetscErrorCode code, const char* call) {
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  throw std::runtime_error(std::string(call) + ": PETSc error " + std::to_string(static_cast<int>(code)) +
                           (text ? std::string(" (") + text + ")" : std::string()));
}
#define GEARVIB_PETSC(call)                       \
  do {                                            \
    const PetscErrorCode code_ = (call);          \
    if (code_ != 0) fail(code_, #call);           \
  } while (false)

/// SlepcInitialize once per process (it starts MPI when nobody has): PETSc's signal handlers are
/// left out (they would take Ctrl-C and SIGSEGV from the program and the Python module), and
/// its errors are returned, not printed, so that they reach the caller as one message.
void initialize() {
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

/// Ranks of the MPI run whose rank 0 this process is (1: solves stay on this process).
int g_ranks = 1;
bool g_workers_stopped = false;

MPI_Comm communicator() { return g_ranks > 1 ? PETSC_COMM_WORLD : PETSC_COMM_SELF; }

enum Command : int { kConstruct = 1, kFactor, kEigenpairs, kSolve, kDestroy, kStop };
using Message = std::array<double, 6>;  // command, then its numbers (integers are exact in a double)

/// The command broadcast from rank 0, non-blocking on every rank so that a waiting worker can
/// sleep between tests: a blocking MPI_Bcast spins its core, which rank 0's two-thread meshing,
/// assembly and fit need.
void exchange(Message& m, bool sleep_while_waiting) {
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Ibcast(m.data(), static_cast<int>(m.size()), MPI_DOUBLE, 0, PETSC_COMM_WORLD, &request);
  int done = 0;
  MPI_Test(&request, &done, MPI_STATUS_IGNORE);
  while (!done) {
    if (sleep_while_waiting) std::this_thread::sleep_for(std::chrono::microseconds(500));
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
  }
}

/// What a negative INFOG(1) of MUMPS 5.5 means, for the codes a user can act on (its users'
/// guide, section 8, has them all).
std::string mumps_status(PetscInt status) {
  switch (status) {
    case -8: case -9: case -11: case -12: case -14: case -15: case -17: case -20:
      return "a work array too small: raise ICNTL(14), -st_mat_mumps_icntl_14 in PETSC_OPTIONS";
    case -13: return "memory could not be allocated";
    case -19: return "the memory ICNTL(23) allows is too small";
    case -38: return "a parallel analysis (ICNTL(28) = 2) asked for, and this MUMPS has neither PT-Scotch nor ParMETIS";
    case -90: return "an out-of-core file error (ICNTL(22) = 1: check OOC_TMPDIR)";
    default: return "see the MUMPS users' guide for the code";
  }
}

/// Rank 0 tells the workers what comes next (nothing on one process).
void broadcast(Message m) {
  if (g_ranks > 1) exchange(m, false);
}

}  // namespace

/// Rank r's block of rows of an n-row matrix or vector on `ranks` ranks: rows [first(r),
/// first(r + 1)), the same split on every rank (PETSc's own for PETSC_DECIDE).
struct Rows {
  PetscInt n = 0;
  int ranks = 1, rank = 0;
  PetscInt first(int r) const { return static_cast<PetscInt>((static_cast<long long>(n) * r) / ranks); }
  PetscInt local() const { return first(rank + 1) - first(rank); }
  /// counts and displacements of every rank's block, for MPI_Scatterv and MPI_Gatherv
  std::vector<int> counts() const {
    std::vector<int> c(static_cast<std::size_t>(ranks));
    for (int r = 0; r < ranks; ++r) c[static_cast<std::size_t>(r)] = static_cast<int>(first(r + 1) - first(r));
    return c;
  }
  std::vector<int> displacements() const {
    std::vector<int> d(static_cast<std::size_t>(ranks));
    for (int r = 0; r < ranks; ++r) d[static_cast<std::size_t>(r)] = static_cast<int>(first(r));
    return d;
  }
  /// This rank's rows of `full` (rank 0's whole vector; null on the others) into `mine`.
  void scatter(const double* full, double* mine) const {
    if (ranks == 1) {
      std::copy(full, full + n, mine);
      return;
    }
    const std::vector<int> c = counts(), d = displacements();
    MPI_Scatterv(full, c.data(), d.data(), MPI_DOUBLE, mine, static_cast<int>(local()), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  }
  /// Every rank's rows into rank 0's whole vector `full` (null on the others).
  void gather(const double* mine, double* full) const {
    if (ranks == 1) {
      std::copy(mine, mine + n, full);
      return;
    }
    const std::vector<int> c = counts(), d = displacements();
    MPI_Gatherv(mine, static_cast<int>(local()), MPI_DOUBLE, full, c.data(), d.data(), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  }
};

/// The PETSc objects and the collective operations, the same on every rank.
struct SlepcShiftInvert::Impl {
  Mat K = nullptr, M = nullptr;
  EPS eps = nullptr;
  KSP ksp = nullptr;
  Rows rows;            ///< the rows held here
  double factor_entries = 0.0;
  std::vector<Vec> deflation;

  /// An MPI AIJ matrix of this rank's rows of a compressed, symmetric Eigen matrix (its columns
  /// are the rows), which rank 0 holds whole (`a` is null on the other ranks): rank 0 sends each
  /// rank its rows' pointers, column indices and values, and keeps its own in place.
  Mat matrix(const Eigen::SparseMatrix<double>* a) const {
    static_assert(sizeof(PetscInt) == sizeof(int), "PetscInt is the Eigen storage index");
    const PetscInt local = rows.local();
    std::vector<int> pointers, columns;
    std::vector<double> values;
    const int* p = a ? a->outerIndexPtr() : nullptr;
    const int* c = a ? a->innerIndexPtr() : nullptr;
    const double* v = a ? a->valuePtr() : nullptr;
    if (rows.ranks > 1) {
      // rank r's entries are [outer[first(r)], outer[first(r + 1)]) of rank 0's arrays
      std::vector<int> row_counts = rows.counts(), row_starts = rows.displacements(), entries, entry_starts;
      if (rows.rank == 0)
        for (int r = 0; r < rows.ranks; ++r) {
          entry_starts.push_back(p[rows.first(r)]);
          entries.push_back(p[rows.first(r + 1)] - p[rows.first(r)]);
        }
      int mine = 0;
      MPI_Scatter(entries.data(), 1, MPI_INT, &mine, 1, MPI_INT, 0, PETSC_COMM_WORLD);
      if (rows.rank != 0) {
        pointers.resize(static_cast<std::size_t>(local) + 1);
        columns.resize(static_cast<std::size_t>(mine));
        values.resize(static_cast<std::size_t>(mine));
      }
      // rank 0 keeps its rows where they are: its block starts at row 0 and entry 0
      const auto receive = [&](auto* into) { return rows.rank == 0 ? MPI_IN_PLACE : static_cast<void*>(into); };
      MPI_Scatterv(p, row_counts.data(), row_starts.data(), MPI_INT, receive(pointers.data()), static_cast<int>(local), MPI_INT, 0,
                   PETSC_COMM_WORLD);
      MPI_Scatterv(c, entries.data(), entry_starts.data(), MPI_INT, receive(columns.data()), mine, MPI_INT, 0, PETSC_COMM_WORLD);
      MPI_Scatterv(v, entries.data(), entry_starts.data(), MPI_DOUBLE, receive(values.data()), mine, MPI_DOUBLE, 0,
                   PETSC_COMM_WORLD);
      if (rows.rank != 0) {
        const int shift = pointers.front();
        for (std::size_t i = 0; i + 1 < pointers.size(); ++i) pointers[i] -= shift;
        pointers.back() = mine;
        p = pointers.data(), c = columns.data(), v = values.data();
      }
    }
    Mat m = nullptr;
    GEARVIB_PETSC(MatCreate(communicator(), &m));
    GEARVIB_PETSC(MatSetSizes(m, local, local, rows.n, rows.n));
    GEARVIB_PETSC(MatSetType(m, MATAIJ));
    if (rows.ranks > 1) {
      GEARVIB_PETSC(MatMPIAIJSetPreallocationCSR(m, p, c, v));
    } else {
      GEARVIB_PETSC(MatSeqAIJSetPreallocationCSR(m, p, c, v));
    }
    GEARVIB_PETSC(MatSetOption(m, MAT_SYMMETRIC, PETSC_TRUE));
    GEARVIB_PETSC(MatSetOption(m, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
    return m;
  }

  void construct(PetscInt size, double sigma, const Eigen::SparseMatrix<double>* k, const Eigen::SparseMatrix<double>* m) {
    rows.n = size;
    rows.ranks = g_ranks;
    if (g_ranks > 1) MPI_Comm_rank(PETSC_COMM_WORLD, &rows.rank);
    K = matrix(k);
    M = matrix(m);
    GEARVIB_PETSC(EPSCreate(communicator(), &eps));
    GEARVIB_PETSC(EPSSetOperators(eps, K, M));
    GEARVIB_PETSC(EPSSetProblemType(eps, EPS_GHEP));
    GEARVIB_PETSC(EPSSetType(eps, EPSKRYLOVSCHUR));
    GEARVIB_PETSC(EPSSetWhichEigenpairs(eps, EPS_TARGET_MAGNITUDE));
    GEARVIB_PETSC(EPSSetTarget(eps, sigma));
    // No purification x ← (K − σM)⁻¹Mx at the end: it raises any rigid-body rounding in a
    // vector by (λ − σ)/|σ| (1e8 on n = 1: M-orthogonality fell to 8e-9, docs/benchmarks.md).
    GEARVIB_PETSC(EPSSetPurify(eps, PETSC_FALSE));
    ST st = nullptr;
    GEARVIB_PETSC(EPSGetST(eps, &st));
    GEARVIB_PETSC(STSetType(st, STSINVERT));
    GEARVIB_PETSC(STGetKSP(st, &ksp));
    GEARVIB_PETSC(KSPSetType(ksp, KSPPREONLY));
    PC pc = nullptr;
    GEARVIB_PETSC(KSPGetPC(ksp, &pc));
    GEARVIB_PETSC(PCSetType(pc, PCCHOLESKY));
    GEARVIB_PETSC(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
    GEARVIB_PETSC(KSPSetErrorIfNotConverged(ksp, PETSC_TRUE));
  }

  /// EPSSetUp builds K − σM and factors it (STSetUp → KSPSetUp → PCSetUp); "" or why not.
  /// `indefinite`: the failure says K − σM is not positive definite (a zero or negative pivot),
  /// not that MUMPS itself stopped (memory, an option this MUMPS lacks, …).
  std::string factor(bool& indefinite) {
    indefinite = true;
    const PetscErrorCode code = EPSSetUp(eps);
    PC pc = nullptr;
    KSPGetPC(ksp, &pc);
    PCFailedReason reason = PC_NOERROR;
    if (pc) PCGetFailedReason(pc, &reason);
    if (code != 0 || reason != PC_NOERROR) {
      const char* text = nullptr;
      PetscErrorMessage(code, &text, nullptr);
      const std::string why = code ? (text ? text : "PETSc error") : PCFailedReasons[reason];
      // MUMPS's own status, INFOG(1) < 0 when it stopped; −10: numerically singular
      Mat F = nullptr;
      PetscInt status = 0, detail = 0;
      if (pc && PCFactorGetMatrix(pc, &F) == 0 && F && MatMumpsGetInfog(F, 1, &status) == 0) MatMumpsGetInfog(F, 2, &detail);
      if (status < 0 && status != -10) {
        indefinite = false;
        return "MUMPS stopped with INFOG(1) = " + std::to_string(status) + ", INFOG(2) = " + std::to_string(detail) + " (" +
               mumps_status(status) + "; " + why + ")";
      }
      return "MUMPS could not factor it (" + why + ")";
    }
    // MUMPS's count of negative pivots (INFOG(12), the same on every rank): the bounds read the
    // residuals in the (K − σM)⁻¹ norm, which needs K − σM positive definite, as CHOLMOD does.
    Mat F = nullptr;
    GEARVIB_PETSC(PCFactorGetMatrix(pc, &F));
    PetscInt negative = 0, entries = 0;
    GEARVIB_PETSC(MatMumpsGetInfog(F, 12, &negative));
    GEARVIB_PETSC(MatMumpsGetInfog(F, 29, &entries));  // entries of the factor, over all ranks; < 0: millions
    factor_entries = entries < 0 ? -1e6 * static_cast<double>(entries) : static_cast<double>(entries);
    return negative > 0 ? "MUMPS found " + std::to_string(negative) + " negative pivots" : "";
  }

  SlepcResult eigenpairs(int nev, int ncv, double tolerance, int n_rigid, const Eigen::MatrixXd* rigid) {
    SlepcResult out;
    for (Vec& v : deflation) VecDestroy(&v);
    deflation.clear();
    for (int j = 0; j < n_rigid; ++j) {
      Vec v = nullptr;
      GEARVIB_PETSC(MatCreateVecs(K, &v, nullptr));
      PetscScalar* x = nullptr;
      GEARVIB_PETSC(VecGetArray(v, &x));
      rows.scatter(rigid ? rigid->col(j).data() : nullptr, x);
      GEARVIB_PETSC(VecRestoreArray(v, &x));
      deflation.push_back(v);
    }
    if (n_rigid > 0) GEARVIB_PETSC(EPSSetDeflationSpace(eps, n_rigid, deflation.data()));
    GEARVIB_PETSC(EPSSetDimensions(eps, nev, ncv, PETSC_DEFAULT));
    GEARVIB_PETSC(EPSSetTolerances(eps, tolerance, 1000));
    GEARVIB_PETSC(EPSSetConvergenceTest(eps, EPS_CONV_REL));
    PetscInt before = 0;
    GEARVIB_PETSC(KSPGetTotalIterations(ksp, &before));
    GEARVIB_PETSC(EPSSolve(eps));
    PetscInt after = 0, converged = 0, restarts = 0;
    GEARVIB_PETSC(KSPGetTotalIterations(ksp, &after));
    GEARVIB_PETSC(EPSGetConverged(eps, &converged));
    GEARVIB_PETSC(EPSGetIterationNumber(eps, &restarts));
    EPSConvergedReason why = EPS_CONVERGED_ITERATING;
    GEARVIB_PETSC(EPSGetConvergedReason(eps, &why));
    out.n_converged = static_cast<int>(converged);
    out.n_restarts = static_cast<int>(restarts);
    out.n_solves = static_cast<int>(after - before);
    out.converged = why > 0 && converged >= nev;
    if (!out.converged) out.reason = EPSConvergedReasons[why];
    const int count = std::min<int>(nev, static_cast<int>(converged));
    out.lambda.resize(count);
    out.vectors.resize(rows.rank == 0 ? rows.n : 0, count);  // gathered on rank 0
    Vec xr = nullptr;
    GEARVIB_PETSC(MatCreateVecs(K, &xr, nullptr));
    // EPS_TARGET_MAGNITUDE sorts by |λ − σ|: ascending λ, all above σ
    for (int j = 0; j < count; ++j) {
      PetscScalar kr = 0.0, ki = 0.0;
      GEARVIB_PETSC(EPSGetEigenpair(eps, j, &kr, &ki, xr, nullptr));
      out.lambda(j) = kr;
      const PetscScalar* x = nullptr;
      GEARVIB_PETSC(VecGetArrayRead(xr, &x));
      rows.gather(x, rows.rank == 0 ? out.vectors.col(j).data() : nullptr);
      GEARVIB_PETSC(VecRestoreArrayRead(xr, &x));
    }
    VecDestroy(&xr);
    return out;
  }

  /// (K − σM)⁻¹ b for `columns` right-hand sides held in b (rank 0; null on the others) into x
  /// (rank 0), both n × columns, column-major.
  void solve(PetscInt columns, const double* b, double* x) const {
    const auto local = static_cast<std::ptrdiff_t>(rows.local()), n = static_cast<std::ptrdiff_t>(rows.n);
    std::vector<double> b_mine(static_cast<std::size_t>(local * columns)), x_mine(b_mine.size());
    for (std::ptrdiff_t j = 0; j < columns; ++j) rows.scatter(b ? b + j * n : nullptr, b_mine.data() + j * local);
    Mat B = nullptr, X = nullptr;
    GEARVIB_PETSC(MatCreateDense(communicator(), rows.local(), PETSC_DECIDE, rows.n, columns, b_mine.data(), &B));
    GEARVIB_PETSC(MatCreateDense(communicator(), rows.local(), PETSC_DECIDE, rows.n, columns, x_mine.data(), &X));
    const PetscErrorCode code = KSPMatSolve(ksp, B, X);
    MatDestroy(&B);
    MatDestroy(&X);
    if (code != 0) fail(code, "KSPMatSolve");
    for (std::ptrdiff_t j = 0; j < columns; ++j) rows.gather(x_mine.data() + j * local, x ? x + j * n : nullptr);
  }

  ~Impl() {
    for (Vec& v : deflation) VecDestroy(&v);
    EPSDestroy(&eps);
    MatDestroy(&K);
    MatDestroy(&M);
  }
};

SlepcShiftInvert::SlepcShiftInvert(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M, double sigma)
    : impl_(std::make_unique<Impl>()) {
  if (!K.isCompressed() || !M.isCompressed()) throw std::logic_error("SlepcShiftInvert: compressed matrices expected");
  initialize();
  broadcast({{kConstruct, static_cast<double>(K.rows()), sigma}});
  impl_->construct(static_cast<PetscInt>(K.rows()), sigma, &K, &M);
}

SlepcShiftInvert::~SlepcShiftInvert() {
  broadcast({{kDestroy}});
  impl_.reset();
}

bool SlepcShiftInvert::factor(std::string& error, bool& indefinite) {
  broadcast({{kFactor}});
  error = impl_->factor(indefinite);
  return error.empty();
}

SlepcResult SlepcShiftInvert::eigenpairs(int nev, int ncv, double tolerance, const Eigen::MatrixXd* rigid) {
  const int n_rigid = rigid ? static_cast<int>(rigid->cols()) : 0;
  broadcast({{kEigenpairs, static_cast<double>(nev), static_cast<double>(ncv), tolerance, static_cast<double>(n_rigid)}});
  return impl_->eigenpairs(nev, ncv, tolerance, n_rigid, rigid);
}

Eigen::MatrixXd SlepcShiftInvert::solve(const Eigen::MatrixXd& b) const {
  Eigen::MatrixXd x(b.rows(), b.cols());
  if (b.cols() == 0) return x;
  broadcast({{kSolve, static_cast<double>(b.cols())}});
  impl_->solve(static_cast<PetscInt>(b.cols()), b.data(), x.data());
  return x;
}

double SlepcShiftInvert::factor_entries() const { return impl_->factor_entries; }

int mpi_ranks() { return g_ranks; }

std::string SlepcShiftInvert::description() {
  return "SLEPc " + std::to_string(SLEPC_VERSION_MAJOR) + "." + std::to_string(SLEPC_VERSION_MINOR) + "." +
         std::to_string(SLEPC_VERSION_SUBMINOR) + " Krylov-Schur shift-invert + " + factor_description();
}

std::string SlepcShiftInvert::factor_description() {
  return "MUMPS Cholesky (PETSc " + std::to_string(PETSC_VERSION_MAJOR) + "." + std::to_string(PETSC_VERSION_MINOR) + "." +
         std::to_string(PETSC_VERSION_SUBMINOR) + ")" + (g_ranks > 1 ? " on " + std::to_string(g_ranks) + " MPI ranks" : "");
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
  initialize();
  int ranks = 1, rank = 0;
  MPI_Comm_size(PETSC_COMM_WORLD, &ranks);
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  g_ranks = ranks;
  if (rank == 0 && ranks > 1) std::atexit([] { stop_mpi_workers(1); });  // an exit that did not stop them
  return rank;
}

void stop_mpi_workers(int status) {
  if (g_ranks <= 1 || g_workers_stopped) return;
  g_workers_stopped = true;
  broadcast({{kStop, static_cast<double>(status)}});
}

int serve_mpi_workers() {
  std::unique_ptr<SlepcShiftInvert::Impl> impl;
  for (;;) {
    Message m{};
    exchange(m, true);
    try {
      switch (static_cast<int>(m[0])) {
        case kConstruct:
          impl = std::make_unique<SlepcShiftInvert::Impl>();
          impl->construct(static_cast<PetscInt>(m[1]), m[2], nullptr, nullptr);
          break;
        case kFactor: {
          bool indefinite = true;
          impl->factor(indefinite);
          break;
        }
        case kEigenpairs: impl->eigenpairs(static_cast<int>(m[1]), static_cast<int>(m[2]), m[3], static_cast<int>(m[4]), nullptr); break;
        case kSolve: impl->solve(static_cast<PetscInt>(m[1]), nullptr, nullptr); break;
        case kDestroy: impl.reset(); break;
        case kStop: return static_cast<int>(m[1]);
        default: return 1;
      }
    } catch (const std::runtime_error&) {
      // rank 0 met the same failure in the same collective call and reports it
    }
  }
}

}  // namespace gearvib::fem
