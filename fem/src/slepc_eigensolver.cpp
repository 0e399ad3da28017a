// SLEPc Krylov–Schur + MUMPS Cholesky on one process (see slepc_eigensolver.hpp).
#include "slepc_eigensolver.hpp"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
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

/// A sequential AIJ copy of a compressed, symmetric Eigen matrix: its columns are the rows.
Mat to_petsc(const Eigen::SparseMatrix<double>& a) {
  static_assert(sizeof(PetscInt) == sizeof(int), "PetscInt is the Eigen storage index");
  Mat m = nullptr;
  GEARVIB_PETSC(MatCreate(PETSC_COMM_SELF, &m));
  GEARVIB_PETSC(MatSetSizes(m, a.rows(), a.cols(), a.rows(), a.cols()));
  GEARVIB_PETSC(MatSetType(m, MATSEQAIJ));
  GEARVIB_PETSC(MatSeqAIJSetPreallocationCSR(m, a.outerIndexPtr(), a.innerIndexPtr(), a.valuePtr()));
  GEARVIB_PETSC(MatSetOption(m, MAT_SYMMETRIC, PETSC_TRUE));
  GEARVIB_PETSC(MatSetOption(m, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  return m;
}

}  // namespace

struct SlepcShiftInvert::Impl {
  Mat K = nullptr, M = nullptr;
  EPS eps = nullptr;
  KSP ksp = nullptr;
  PetscInt n = 0;
  double sigma = 0.0;
  std::vector<Vec> deflation;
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
  Impl& d = *impl_;
  d.n = static_cast<PetscInt>(K.rows());
  d.sigma = sigma;
  d.K = to_petsc(K);
  d.M = to_petsc(M);
  GEARVIB_PETSC(EPSCreate(PETSC_COMM_SELF, &d.eps));
  GEARVIB_PETSC(EPSSetOperators(d.eps, d.K, d.M));
  GEARVIB_PETSC(EPSSetProblemType(d.eps, EPS_GHEP));
  GEARVIB_PETSC(EPSSetType(d.eps, EPSKRYLOVSCHUR));
  GEARVIB_PETSC(EPSSetWhichEigenpairs(d.eps, EPS_TARGET_MAGNITUDE));
  GEARVIB_PETSC(EPSSetTarget(d.eps, sigma));
  GEARVIB_PETSC(EPSSetPurify(d.eps, PETSC_FALSE));
  ST st = nullptr;
  GEARVIB_PETSC(EPSGetST(d.eps, &st));
  GEARVIB_PETSC(STSetType(st, STSINVERT));
  GEARVIB_PETSC(STGetKSP(st, &d.ksp));
  GEARVIB_PETSC(KSPSetType(d.ksp, KSPPREONLY));
  PC pc = nullptr;
  GEARVIB_PETSC(KSPGetPC(d.ksp, &pc));
  GEARVIB_PETSC(PCSetType(pc, PCCHOLESKY));
  GEARVIB_PETSC(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS));
  GEARVIB_PETSC(KSPSetErrorIfNotConverged(d.ksp, PETSC_TRUE));
}

SlepcShiftInvert::~SlepcShiftInvert() = default;

bool SlepcShiftInvert::factor(std::string& error) {
  Impl& d = *impl_;
  // EPSSetUp builds K − σM and factors it (STSetUp → KSPSetUp → PCSetUp).
  const PetscErrorCode code = EPSSetUp(d.eps);
  PC pc = nullptr;
  KSPGetPC(d.ksp, &pc);
  PCFailedReason reason = PC_NOERROR;
  if (pc) PCGetFailedReason(pc, &reason);
  if (code != 0 || reason != PC_NOERROR) {
    const char* text = nullptr;
    PetscErrorMessage(code, &text, nullptr);
    error = "MUMPS could not factor it (" + std::string(code ? (text ? text : "PETSc error") : PCFailedReasons[reason]) + ")";
    return false;
  }
  // MUMPS's count of negative pivots (INFOG(12), kept for symmetric factors): the bounds read
  // the residuals in the (K − σM)⁻¹ norm, which needs K − σM positive definite, as CHOLMOD does.
  Mat F = nullptr;
  GEARVIB_PETSC(PCFactorGetMatrix(pc, &F));
  PetscInt negative = 0;
  GEARVIB_PETSC(MatMumpsGetInfog(F, 12, &negative));
  if (negative > 0) {
    error = "MUMPS found " + std::to_string(negative) + " negative pivots";
    return false;
  }
  return true;
}

SlepcResult SlepcShiftInvert::eigenpairs(int nev, int ncv, double tolerance, const Eigen::MatrixXd* rigid) {
  Impl& d = *impl_;
  SlepcResult out;
  for (Vec& v : d.deflation) VecDestroy(&v);
  d.deflation.clear();
  if (rigid && rigid->cols() > 0) {
    for (Eigen::Index j = 0; j < rigid->cols(); ++j) {
      Vec v = nullptr;
      GEARVIB_PETSC(MatCreateVecs(d.K, &v, nullptr));
      PetscScalar* x = nullptr;
      GEARVIB_PETSC(VecGetArray(v, &x));
      Eigen::Map<Eigen::VectorXd>(x, d.n) = rigid->col(j);
      GEARVIB_PETSC(VecRestoreArray(v, &x));
      d.deflation.push_back(v);
    }
    GEARVIB_PETSC(EPSSetDeflationSpace(d.eps, static_cast<PetscInt>(d.deflation.size()), d.deflation.data()));
  }
  GEARVIB_PETSC(EPSSetDimensions(d.eps, nev, ncv, PETSC_DEFAULT));
  GEARVIB_PETSC(EPSSetTolerances(d.eps, tolerance, 1000));
  GEARVIB_PETSC(EPSSetConvergenceTest(d.eps, EPS_CONV_REL));
  PetscInt before = 0;
  GEARVIB_PETSC(KSPGetTotalIterations(d.ksp, &before));
  GEARVIB_PETSC(EPSSolve(d.eps));
  PetscInt after = 0, converged = 0, restarts = 0;
  GEARVIB_PETSC(KSPGetTotalIterations(d.ksp, &after));
  GEARVIB_PETSC(EPSGetConverged(d.eps, &converged));
  GEARVIB_PETSC(EPSGetIterationNumber(d.eps, &restarts));
  EPSConvergedReason why = EPS_CONVERGED_ITERATING;
  GEARVIB_PETSC(EPSGetConvergedReason(d.eps, &why));
  out.n_converged = static_cast<int>(converged);
  out.n_restarts = static_cast<int>(restarts);
  out.n_solves = static_cast<int>(after - before);
  out.converged = why > 0 && converged >= nev;
  if (!out.converged) out.reason = EPSConvergedReasons[why];
  const int count = std::min<int>(nev, static_cast<int>(converged));
  out.lambda.resize(count);
  out.vectors.resize(d.n, count);
  Vec xr = nullptr;
  GEARVIB_PETSC(MatCreateVecs(d.K, &xr, nullptr));
  // EPS_TARGET_MAGNITUDE sorts by |λ − σ|: ascending λ, all above σ
  for (int j = 0; j < count; ++j) {
    PetscScalar kr = 0.0, ki = 0.0;
    GEARVIB_PETSC(EPSGetEigenpair(d.eps, j, &kr, &ki, xr, nullptr));
    out.lambda(j) = kr;
    const PetscScalar* x = nullptr;
    GEARVIB_PETSC(VecGetArrayRead(xr, &x));
    out.vectors.col(j) = Eigen::Map<const Eigen::VectorXd>(x, d.n);
    GEARVIB_PETSC(VecRestoreArrayRead(xr, &x));
  }
  VecDestroy(&xr);
  return out;
}

Eigen::MatrixXd SlepcShiftInvert::solve(const Eigen::MatrixXd& b) const {
  const Impl& d = *impl_;
  Eigen::MatrixXd x(b.rows(), b.cols());
  if (b.cols() == 0) return x;
  Eigen::MatrixXd in = b;  // PETSc's dense matrix wraps the array, not a const one
  Mat B = nullptr, X = nullptr;
  GEARVIB_PETSC(MatCreateSeqDense(PETSC_COMM_SELF, d.n, static_cast<PetscInt>(b.cols()), in.data(), &B));
  GEARVIB_PETSC(MatCreateSeqDense(PETSC_COMM_SELF, d.n, static_cast<PetscInt>(b.cols()), x.data(), &X));
  const PetscErrorCode code = KSPMatSolve(d.ksp, B, X);
  MatDestroy(&B);
  MatDestroy(&X);
  if (code != 0) fail(code, "KSPMatSolve");
  return x;
}

std::string SlepcShiftInvert::description() {
  return "SLEPc " + std::to_string(SLEPC_VERSION_MAJOR) + "." + std::to_string(SLEPC_VERSION_MINOR) + "." +
         std::to_string(SLEPC_VERSION_SUBMINOR) + " Krylov-Schur shift-invert + MUMPS Cholesky (PETSc " +
         std::to_string(PETSC_VERSION_MAJOR) + "." + std::to_string(PETSC_VERSION_MINOR) + "." +
         std::to_string(PETSC_VERSION_SUBMINOR) + ")";
}

}  // namespace gearvib::fem
