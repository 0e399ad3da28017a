// SLEPc Krylov–Schur + MUMPS Cholesky, on one process or on the ranks of an MPI run (see
// slepc_eigensolver.hpp).
//
// Under MPI, rank 0 runs the program (mesh, assembly, outputs) and holds K, M and the Krylov
// vectors; every rank takes part in MUMPS's factorization and solves, which MUMPS distributes
// over all of them whatever rank holds the matrix. The other ranks wait in serve_mpi_workers()
// for rank 0's commands: each operation below is one broadcast command followed by the same
// PETSc calls on every rank (Impl's members), with empty local data on the workers.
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

/// Rank 0 tells the workers what comes next (nothing on one process).
void broadcast(Message m) {
  if (g_ranks > 1) exchange(m, false);
}

}  // namespace

/// The PETSc objects and the collective operations, the same on every rank.
struct SlepcShiftInvert::Impl {
  Mat K = nullptr, M = nullptr;
  EPS eps = nullptr;
  KSP ksp = nullptr;
  PetscInt n = 0;       ///< global size
  PetscInt local = 0;   ///< rows held here: all of them on rank 0, none on a worker
  double factor_entries = 0.0;
  std::vector<Vec> deflation;

  /// An AIJ copy of a compressed, symmetric Eigen matrix (its columns are the rows); `a` is null
  /// on a worker.
  Mat matrix(const Eigen::SparseMatrix<double>* a) const {
    static_assert(sizeof(PetscInt) == sizeof(int), "PetscInt is the Eigen storage index");
    Mat m = nullptr;
    GEARVIB_PETSC(MatCreate(communicator(), &m));
    GEARVIB_PETSC(MatSetSizes(m, local, local, n, n));
    GEARVIB_PETSC(MatSetType(m, MATAIJ));
    const int empty_rows[1] = {0};
    const int* rows = a ? a->outerIndexPtr() : empty_rows;
    const int* columns = a ? a->innerIndexPtr() : nullptr;
    const double* values = a ? a->valuePtr() : nullptr;
    if (g_ranks > 1) {
      GEARVIB_PETSC(MatMPIAIJSetPreallocationCSR(m, rows, columns, values));
    } else {
      GEARVIB_PETSC(MatSeqAIJSetPreallocationCSR(m, rows, columns, values));
    }
    GEARVIB_PETSC(MatSetOption(m, MAT_SYMMETRIC, PETSC_TRUE));
    GEARVIB_PETSC(MatSetOption(m, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
    return m;
  }

  void construct(PetscInt size, double sigma, const Eigen::SparseMatrix<double>* k, const Eigen::SparseMatrix<double>* m) {
    n = size;
    local = k ? size : 0;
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
  std::string factor() {
    const PetscErrorCode code = EPSSetUp(eps);
    PC pc = nullptr;
    KSPGetPC(ksp, &pc);
    PCFailedReason reason = PC_NOERROR;
    if (pc) PCGetFailedReason(pc, &reason);
    if (code != 0 || reason != PC_NOERROR) {
      const char* text = nullptr;
      PetscErrorMessage(code, &text, nullptr);
      return "MUMPS could not factor it (" + std::string(code ? (text ? text : "PETSc error") : PCFailedReasons[reason]) + ")";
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
      if (rigid) {
        PetscScalar* x = nullptr;
        GEARVIB_PETSC(VecGetArray(v, &x));
        Eigen::Map<Eigen::VectorXd>(x, local) = rigid->col(j);
        GEARVIB_PETSC(VecRestoreArray(v, &x));
      }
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
    out.vectors.resize(local, count);
    Vec xr = nullptr;
    GEARVIB_PETSC(MatCreateVecs(K, &xr, nullptr));
    // EPS_TARGET_MAGNITUDE sorts by |λ − σ|: ascending λ, all above σ
    for (int j = 0; j < count; ++j) {
      PetscScalar kr = 0.0, ki = 0.0;
      GEARVIB_PETSC(EPSGetEigenpair(eps, j, &kr, &ki, xr, nullptr));
      out.lambda(j) = kr;
      const PetscScalar* x = nullptr;
      GEARVIB_PETSC(VecGetArrayRead(xr, &x));
      out.vectors.col(j) = Eigen::Map<const Eigen::VectorXd>(x, local);
      GEARVIB_PETSC(VecRestoreArrayRead(xr, &x));
    }
    VecDestroy(&xr);
    return out;
  }

  /// (K − σM)⁻¹ b for `columns` right-hand sides held in b (rank 0) into x.
  void solve(PetscInt columns, double* b, double* x) const {
    Mat B = nullptr, X = nullptr;
    GEARVIB_PETSC(MatCreateDense(communicator(), local, PETSC_DECIDE, n, columns, b, &B));
    GEARVIB_PETSC(MatCreateDense(communicator(), local, PETSC_DECIDE, n, columns, x, &X));
    const PetscErrorCode code = KSPMatSolve(ksp, B, X);
    MatDestroy(&B);
    MatDestroy(&X);
    if (code != 0) fail(code, "KSPMatSolve");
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

bool SlepcShiftInvert::factor(std::string& error) {
  broadcast({{kFactor}});
  error = impl_->factor();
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
  Eigen::MatrixXd in = b;  // PETSc's dense matrix wraps the array, not a const one
  broadcast({{kSolve, static_cast<double>(b.cols())}});
  impl_->solve(static_cast<PetscInt>(b.cols()), in.data(), x.data());
  return x;
}

double SlepcShiftInvert::factor_entries() const { return impl_->factor_entries; }

int mpi_ranks() { return g_ranks; }

std::string SlepcShiftInvert::description() {
  return "SLEPc " + std::to_string(SLEPC_VERSION_MAJOR) + "." + std::to_string(SLEPC_VERSION_MINOR) + "." +
         std::to_string(SLEPC_VERSION_SUBMINOR) + " Krylov-Schur shift-invert + MUMPS Cholesky (PETSc " +
         std::to_string(PETSC_VERSION_MAJOR) + "." + std::to_string(PETSC_VERSION_MINOR) + "." +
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
        case kFactor: impl->factor(); break;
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
