// SLEPc Krylov–Schur + MUMPS Cholesky, on one process or on the ranks of an MPI run (see
// slepc_eigensolver.hpp).
//
// Under MPI, rank 0 runs the program (the mesh, which it splits, and the outputs), and every rank
// assembles its own rows of K and M from its part of the mesh (rank_dofs.hpp, row_assembly.hpp):
// no process holds the whole of either. The PETSc matrices and every Krylov vector are split over the ranks by
// contiguous, rank-ascending blocks of rows (Rows; the reference coordinates, numbered last,
// fall on the last rank): rank 0 scatters the deflation vectors and right-hand sides before they
// are used, and gathers the solutions; the eigenvectors stay on the ranks (rank_modes.hpp). So SLEPc's orthogonalization and products
// with M run on every rank, as MUMPS's factorization and solves do, and so do the products of
// the rigid-body deflation and the accuracy bounds (times(), residual_sums()) and of the
// condensation. The other ranks wait in serve_mpi_workers() (mpi_runtime.cpp) for rank 0's
// commands: each operation below is one broadcast Command followed by the same PETSc calls on
// every rank (Impl's members; run_worker_command() on the workers).
#include "slepc_eigensolver.hpp"

#include "gearvib/fem/mpi.hpp"
#include "mpi_runtime.hpp"
#include "body_fit.hpp"
#include "field_pieces.hpp"
#include "rank_modes.hpp"
#include "rank_dofs.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include <petscksp.h>
#include <slepceps.h>

namespace gearvib::fem {

namespace {

/// The command with these numbers.
Command command(CommandKind kind, int columns = 0, int which = 0) {
  Command c;
  c.kind = kind, c.columns = columns, c.which = which;
  return c;
}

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

}  // namespace

/// Rank r's block of rows of an n-row matrix or vector on `ranks` ranks: rows [first(r),
/// first(r + 1)), the same split on every rank (assembled_rows.hpp).
struct Rows {
  PetscInt n = 0;
  int ranks = 1, rank = 0;
  std::vector<int> firsts{0, 0};
  PetscInt first(int r) const { return static_cast<PetscInt>(firsts[static_cast<std::size_t>(r)]); }
  PetscInt local() const { return first(rank + 1) - first(rank); }
  /// This rank's rows of `full` (rank 0's whole vector; null on the others) into `mine`.
  void scatter(const double* full, double* mine) const {
    if (ranks == 1) {
      std::copy(full, full + n, mine);
      return;
    }
    const std::vector<int> c = rows_of_each_rank(firsts);
    MPI_Scatterv(full, c.data(), firsts.data(), MPI_DOUBLE, mine, static_cast<int>(local()), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  }
  /// Every rank's rows into rank 0's whole vector `full` (null on the others).
  void gather(const double* mine, double* full) const {
    if (ranks == 1) {
      std::copy(mine, mine + n, full);
      return;
    }
    const std::vector<int> c = rows_of_each_rank(firsts);
    MPI_Gatherv(mine, static_cast<int>(local()), MPI_DOUBLE, full, c.data(), firsts.data(), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  }
};

/// This rank's rows of an MPI AIJ matrix, read in place: its diagonal block (columns of this
/// rank, numbered from `first`) and its off-diagonal block (columns through PETSc's ascending
/// `colmap`), merged so that each row's columns ascend as in the whole matrix.
class LocalRows {
 public:
  LocalRows(Mat a, PetscInt first) : first_(first) {
    PetscBool one_process = PETSC_FALSE;
    GEARVIB_PETSC(PetscObjectTypeCompare(reinterpret_cast<PetscObject>(a), MATSEQAIJ, &one_process));
    if (one_process) {
      diagonal_ = a;  // all rows and columns: no off-diagonal block
    } else {
      GEARVIB_PETSC(MatMPIAIJGetSeqAIJ(a, &diagonal_, &off_, &colmap_));
      open(off_, o_);
    }
    open(diagonal_, d_);
  }
  ~LocalRows() {
    close(diagonal_, d_);
    if (off_) close(off_, o_);
  }
  LocalRows(const LocalRows&) = delete;
  LocalRows& operator=(const LocalRows&) = delete;
  /// visit(column, value) for each entry of local row k, columns ascending.
  template <typename Visit>
  void visit(PetscInt k, const Visit& visit) const {
    PetscInt o = off_ ? o_.i[k] : 0;
    const PetscInt o_end = off_ ? o_.i[k + 1] : 0;
    for (; o < o_end && colmap_[o_.j[o]] < first_; ++o) visit(colmap_[o_.j[o]], o_.v[o]);
    for (PetscInt d = d_.i[k]; d < d_.i[k + 1]; ++d) visit(first_ + d_.j[d], d_.v[d]);
    for (; o < o_end; ++o) visit(colmap_[o_.j[o]], o_.v[o]);
  }

 private:
  struct Csr {
    PetscInt n = 0;
    const PetscInt *i = nullptr, *j = nullptr;
    const PetscScalar* v = nullptr;
  };
  static void open(Mat block, Csr& c) {
    PetscBool done = PETSC_FALSE;
    GEARVIB_PETSC(MatGetRowIJ(block, 0, PETSC_FALSE, PETSC_FALSE, &c.n, &c.i, &c.j, &done));
    if (!done) throw std::runtime_error("MatGetRowIJ: no compressed rows of a local block");
    GEARVIB_PETSC(MatSeqAIJGetArrayRead(block, &c.v));
  }
  static void close(Mat block, Csr& c) {
    PetscBool done = PETSC_FALSE;
    MatSeqAIJRestoreArrayRead(block, &c.v);
    MatRestoreRowIJ(block, 0, PETSC_FALSE, PETSC_FALSE, &c.n, &c.i, &c.j, &done);
  }
  PetscInt first_;
  Mat diagonal_ = nullptr, off_ = nullptr;
  const PetscInt* colmap_ = nullptr;
  Csr d_, o_;
};

/// Right-hand sides per MUMPS solve of the accuracy bounds (residual_sums()): MUMPS's solve
/// phase takes work arrays in proportion to the right-hand sides on every rank. At 438k
/// coordinates on two ranks the 41 modes' residuals at once raised rank 0 from 2.26 to
/// 2.80–2.86 GB, 8 at a time to 2.34 GB, in the same time.
constexpr PetscInt kBoundsSolveBlock = 8;

/// The PETSc objects and the collective operations, the same on every rank.
struct SlepcShiftInvert::Impl {
  Mat K = nullptr, M = nullptr;
  EPS eps = nullptr;
  KSP ksp = nullptr;
  Rows rows;            ///< the rows held here
  double factor_entries = 0.0;
  std::vector<Vec> deflation;

  /// The AIJ matrix of this rank's rows in compressed form (copied; pointers from 0, global
  /// columns ascending).
  Mat create(const int* p, const int* c, const double* v) const {
    Mat m = nullptr;
    const PetscInt local = rows.local();
    GEARVIB_PETSC(MatCreate(solve_communicator(), &m));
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

  void split(std::vector<int> firsts) {
    rows.ranks = mpi_ranks();
    rows.rank = mpi_rank();
    if (firsts.size() != static_cast<std::size_t>(mpi_ranks()) + 1 || firsts.front() != 0 || !std::is_sorted(firsts.begin(), firsts.end()))
      throw std::logic_error("SlepcShiftInvert: a split of the rows that is not ascending over every rank");
    rows.n = firsts.back();
    rows.firsts = std::move(firsts);
  }

  /// K and M of one process, compressed and symmetric (their columns are their rows).
  void construct(double sigma, const Eigen::SparseMatrix<double>& k, const Eigen::SparseMatrix<double>& m) {
    static_assert(sizeof(PetscInt) == sizeof(int), "PetscInt is the Eigen storage index");
    split({0, static_cast<int>(k.rows())});
    K = create(k.outerIndexPtr(), k.innerIndexPtr(), k.valuePtr());
    M = create(m.outerIndexPtr(), m.innerIndexPtr(), m.valuePtr());
    operators(sigma);
  }

  /// K and M from the rows each rank assembles (`assemble(first, count)`), split by `firsts`.
  void construct(std::vector<int> firsts, double sigma, const std::function<AssembledRows(int, int)>& assemble) {
    split(std::move(firsts));
    const int first = static_cast<int>(rows.first(rows.rank));
    AssembledRows a = assemble(first, static_cast<int>(rows.local()));
    if (a.k.first != first || a.k.rows() != rows.local() || a.m.rows() != rows.local())
      throw std::logic_error("SlepcShiftInvert: the assembled rows are not this rank's");
    K = create(a.k.pointers.data(), a.k.columns.data(), a.k.values.data());
    a.k = CompressedRows();
    M = create(a.m.pointers.data(), a.m.columns.data(), a.m.values.data());
    a.m = CompressedRows();
    operators(sigma);
  }

  void operators(double sigma) {
    GEARVIB_PETSC(EPSCreate(solve_communicator(), &eps));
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
    // Under mpirun each rank keeps its rows (rank_modes.hpp), the deflated rigid-body modes
    // first; on one process they are whole.
    const bool keep = rows.ranks > 1;
    out.vectors.resize(rows.rank == 0 && !keep ? rows.n : 0, count);
    RankModes& kept = kept_modes();
    if (keep) {
      kept.firsts = rows.firsts;
      kept.local.resize(rows.local(), n_rigid + count);
      for (int j = 0; j < n_rigid; ++j) {
        const PetscScalar* x = nullptr;
        GEARVIB_PETSC(VecGetArrayRead(deflation[static_cast<std::size_t>(j)], &x));
        std::copy_n(x, rows.local(), kept.local.col(j).data());
        GEARVIB_PETSC(VecRestoreArrayRead(deflation[static_cast<std::size_t>(j)], &x));
      }
    }
    Vec xr = nullptr, m_x = nullptr;
    GEARVIB_PETSC(MatCreateVecs(K, &xr, &m_x));
    // EPS_TARGET_MAGNITUDE sorts by |λ − σ|: ascending λ, all above σ
    for (int j = 0; j < count; ++j) {
      PetscScalar kr = 0.0, ki = 0.0;
      GEARVIB_PETSC(EPSGetEigenpair(eps, j, &kr, &ki, xr, nullptr));
      out.lambda(j) = kr;
      // M-normalized by SLEPc already (its B inner product); again in a product of its own
      PetscScalar x_m_x = 0.0;
      GEARVIB_PETSC(MatMult(M, xr, m_x));
      GEARVIB_PETSC(VecDot(xr, m_x, &x_m_x));
      GEARVIB_PETSC(VecScale(xr, 1.0 / std::sqrt(x_m_x)));
      const PetscScalar* x = nullptr;
      GEARVIB_PETSC(VecGetArrayRead(xr, &x));
      if (keep)
        std::copy_n(x, rows.local(), kept.local.col(n_rigid + j).data());
      else
        rows.gather(x, rows.rank == 0 ? out.vectors.col(j).data() : nullptr);
      GEARVIB_PETSC(VecRestoreArrayRead(xr, &x));
    }
    VecDestroy(&xr);
    VecDestroy(&m_x);
    return out;
  }

  /// (K − σM)⁻¹ b for `columns` right-hand sides of this rank's rows: b and x are local ×
  /// columns, column-major; `block` of them per MUMPS solve (all by default).
  void solve_rows(PetscInt columns, double* b, double* x, PetscInt block = 0) const {
    const auto local = static_cast<std::ptrdiff_t>(rows.local());
    if (block <= 0) block = std::max<PetscInt>(columns, 1);
    for (PetscInt j = 0; j < columns; j += block) {
      const PetscInt width = std::min(block, columns - j);
      Mat B = nullptr, X = nullptr;
      GEARVIB_PETSC(MatCreateDense(solve_communicator(), rows.local(), PETSC_DECIDE, rows.n, width, b + j * local, &B));
      GEARVIB_PETSC(MatCreateDense(solve_communicator(), rows.local(), PETSC_DECIDE, rows.n, width, x + j * local, &X));
      const PetscErrorCode code = KSPMatSolve(ksp, B, X);
      MatDestroy(&B);
      MatDestroy(&X);
      if (code != 0) fail(code, "KSPMatSolve");
    }
  }

  /// (K − σM)⁻¹ b for `columns` right-hand sides held in b (rank 0; null on the others) into x
  /// (rank 0), both n × columns, column-major.
  void solve(PetscInt columns, const double* b, double* x) const {
    const auto local = static_cast<std::ptrdiff_t>(rows.local()), n = static_cast<std::ptrdiff_t>(rows.n);
    std::vector<double> b_mine(static_cast<std::size_t>(local * columns)), x_mine(b_mine.size());
    for (std::ptrdiff_t j = 0; j < columns; ++j) rows.scatter(b ? b + j * n : nullptr, b_mine.data() + j * local);
    solve_rows(columns, b_mine.data(), x_mine.data());
    for (std::ptrdiff_t j = 0; j < columns; ++j) rows.gather(x_mine.data() + j * local, x ? x + j * n : nullptr);
  }

  /// The bounds' sums of `columns` modes (rank 0's `phi`, n × columns; null on the others), or
  /// of the modes kept on the ranks (`kept`), each rank over its rows of K and M: each rank takes
  /// its own rows of the modes and the rows outside them that its rows reach (broadcast by rank
  /// 0, or fetched from the ranks that keep them), forms its rows of r = Kφ − ρMφ and solves
  /// them, and the sums are added on rank 0.
  ResidualSums residual_sums(PetscInt columns, const Eigen::MatrixXd* phi, bool kept) const {
    const PetscInt first = rows.first(rows.rank);
    const LocalRows local_rows[2] = {LocalRows(K, first), LocalRows(M, first)};
    // the columns outside this rank's rows that its rows of K and M reach
    std::vector<int> ghosts;
    for (const LocalRows& a : local_rows)
      for (PetscInt k = 0; k < rows.local(); ++k)
        a.visit(k, [&](PetscInt column, double) {
          if (column < first || column >= first + rows.local()) ghosts.push_back(static_cast<int>(column));
        });
    std::sort(ghosts.begin(), ghosts.end());
    ghosts.erase(std::unique(ghosts.begin(), ghosts.end()), ghosts.end());
    Eigen::MatrixXd received;
    const auto local_part = [&]() -> ModeRows {
      if (kept) return ModeRows(kept_modes().local, first, rows.n);
      const Eigen::MatrixXd& all = broadcast_columns(columns, phi, received);
      ModeRows m(all.middleRows(first, rows.local()), first, rows.n);
      m.ghost.resize(static_cast<Eigen::Index>(ghosts.size()), all.cols());
      for (std::size_t g = 0; g < ghosts.size(); ++g) m.ghost.row(static_cast<Eigen::Index>(g)) = all.row(ghosts[g]);
      return m;
    };
    ModeRows modes = local_part();
    if (kept) modes.ghost = kept_values(ghosts);  // from the ranks that hold them
    modes.ghost_rows = std::move(ghosts);
    const auto row = [&](int a, Eigen::Index k, const auto& visit) { local_rows[a].visit(static_cast<PetscInt>(k - first), visit); };
    const auto in_order = [](int groups, const auto& body) {  // a rank to a core: no threads
      for (int g = 0; g < groups; ++g) body(g);
    };
    const auto add = [](long double* values, int count) {
      MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_LONG_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    };
    const auto solve_mine = [&](const Eigen::MatrixXd& r) {
      Eigen::MatrixXd x(r.rows(), r.cols());
      solve_rows(static_cast<PetscInt>(r.cols()), const_cast<double*>(r.data()), x.data(), kBoundsSolveBlock);  // KSPMatSolve only reads B
      return x;
    };
    ResidualSums s = gearvib::fem::residual_sums(modes, row, in_order, add, solve_mine);
    // ρ and φᵀMφ are whole on every rank already; the other sums are added on rank 0
    std::vector<double> partial;
    for (const Eigen::VectorXd* v : {&s.abs_k, &s.abs_m, &s.r_r, &s.k_k, &s.r_z, &s.x_x})
      partial.insert(partial.end(), v->data(), v->data() + v->size());
    partial.insert(partial.end(), s.phi_m_phi.data(), s.phi_m_phi.data() + s.phi_m_phi.size());
    const bool root = rows.rank == 0;
    MPI_Reduce(root ? MPI_IN_PLACE : partial.data(), partial.data(), static_cast<int>(partial.size()), MPI_DOUBLE, MPI_SUM, 0,
               PETSC_COMM_WORLD);
    MPI_Reduce(root ? MPI_IN_PLACE : &s.row_nnz, &s.row_nnz, 1, MPI_DOUBLE, MPI_MAX, 0, PETSC_COMM_WORLD);
    const double* p = partial.data();
    for (Eigen::VectorXd* v : {&s.abs_k, &s.abs_m, &s.r_r, &s.k_k, &s.r_z, &s.x_x}) {
      std::copy_n(p, v->size(), v->data());
      p += v->size();
    }
    std::copy_n(p, s.phi_m_phi.size(), s.phi_m_phi.data());
    return s;
  }

  /// Rank 0's `x` (n × columns) on every rank: rank 0's own, a copy received on the others.
  const Eigen::MatrixXd& broadcast_columns(PetscInt columns, const Eigen::MatrixXd* x, Eigen::MatrixXd& received) const {
    if (rows.rank != 0) received.resize(rows.n, columns);
    double* data = rows.rank == 0 ? const_cast<double*>(x->data()) : received.data();  // the root only sends
    for (PetscInt j = 0; j < columns; ++j)
      MPI_Bcast(data + static_cast<std::ptrdiff_t>(j) * rows.n, static_cast<int>(rows.n), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
    return rows.rank == 0 ? *x : received;
  }

  /// K x (which = 0) or M x (1) for `columns` vectors x (rank 0's; null on the others): each
  /// rank sums its rows, rank 0 gathers them into y (n × columns).
  void times(int which, PetscInt columns, const Eigen::MatrixXd* x, double* y) const {
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::MatrixXd received;
    const RowMajor all = broadcast_columns(columns, x, received);  // a row's columns side by side
    received.resize(0, 0);
    const PetscInt first = rows.first(rows.rank), local = rows.local();
    const LocalRows matrix(which == 0 ? K : M, first);
    RowMajor mine = RowMajor::Zero(local, columns);
    for (PetscInt k = 0; k < local; ++k)
      matrix.visit(k, [&](PetscInt column, double v) { mine.row(k) += v * all.row(column); });
    const Eigen::MatrixXd by_columns = mine;
    for (PetscInt j = 0; j < columns; ++j)
      rows.gather(by_columns.col(j).data(), y ? y + static_cast<std::ptrdiff_t>(j) * rows.n : nullptr);
  }

  /// K (which = 0) or M (1) whole into rank 0's `out` (null on the others), from every rank's
  /// rows; symmetric, so its compressed rows are its compressed columns.
  void gather(int which, Eigen::SparseMatrix<double>* out) const {
    const PetscInt first = rows.first(rows.rank), local = rows.local();
    const LocalRows matrix(which == 0 ? K : M, first);
    std::vector<int> lengths(static_cast<std::size_t>(local)), columns;
    std::vector<double> values;
    for (PetscInt k = 0; k < local; ++k)
      matrix.visit(k, [&](PetscInt column, double v) {
        columns.push_back(static_cast<int>(column));
        values.push_back(v);
        ++lengths[static_cast<std::size_t>(k)];
      });
    const bool root = rows.rank == 0;
    int mine = static_cast<int>(columns.size());
    std::vector<int> entries(root ? static_cast<std::size_t>(rows.ranks) : 0), starts(entries.size());
    MPI_Gather(&mine, 1, MPI_INT, entries.data(), 1, MPI_INT, 0, PETSC_COMM_WORLD);
    long long total = 0;
    for (std::size_t r = 0; r < entries.size(); ++r) starts[r] = static_cast<int>(total), total += entries[r];
    MPI_Bcast(&total, 1, MPI_LONG_LONG, 0, PETSC_COMM_WORLD);  // every rank stops, or none
    if (total > INT_MAX) throw std::runtime_error("a matrix of more than 2^31 entries cannot be gathered on rank 0");
    if (root) {
      out->resize(static_cast<Eigen::Index>(rows.n), static_cast<Eigen::Index>(rows.n));
      out->resizeNonZeros(static_cast<Eigen::Index>(total));
    }
    std::vector<int> all_lengths(root ? static_cast<std::size_t>(rows.n) : 0);
    const std::vector<int> row_counts = rows_of_each_rank(rows.firsts);
    MPI_Gatherv(lengths.data(), static_cast<int>(local), MPI_INT, all_lengths.data(), row_counts.data(), rows.firsts.data(), MPI_INT, 0,
                PETSC_COMM_WORLD);
    MPI_Gatherv(columns.data(), mine, MPI_INT, root ? out->innerIndexPtr() : nullptr, entries.data(), starts.data(), MPI_INT, 0,
                PETSC_COMM_WORLD);
    MPI_Gatherv(values.data(), mine, MPI_DOUBLE, root ? out->valuePtr() : nullptr, entries.data(), starts.data(), MPI_DOUBLE, 0,
                PETSC_COMM_WORLD);
    if (!root) return;
    int* outer = out->outerIndexPtr();
    outer[0] = 0;
    for (PetscInt k = 0; k < rows.n; ++k) outer[k + 1] = outer[k] + all_lengths[static_cast<std::size_t>(k)];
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
  initialize_petsc();
  if (mpi_ranks() > 1) throw std::logic_error("SlepcShiftInvert: under mpirun the ranks assemble K and M");
  impl_->construct(sigma, K, M);
}

SlepcShiftInvert::SlepcShiftInvert(std::vector<int> firsts, double sigma, const std::function<AssembledRows(int first, int count)>& assemble)
    : impl_(std::make_unique<Impl>()) {
  initialize_petsc();
  if (firsts.size() != static_cast<std::size_t>(mpi_ranks()) + 1) throw std::logic_error("SlepcShiftInvert: a split for another number of ranks");
  Command start = command(CommandKind::assemble);
  start.value = sigma;
  broadcast_command(start);
  MPI_Bcast(firsts.data(), mpi_ranks() + 1, MPI_INT, 0, PETSC_COMM_WORLD);
  impl_->construct(std::move(firsts), sigma, assemble);
}

SlepcShiftInvert::~SlepcShiftInvert() {
  broadcast_command(command(CommandKind::destroy));
  impl_.reset();
}

bool SlepcShiftInvert::factor(std::string& error, bool& indefinite) {
  broadcast_command(command(CommandKind::factor));
  error = impl_->factor(indefinite);
  return error.empty();
}

SlepcResult SlepcShiftInvert::eigenpairs(int nev, int ncv, double tolerance, const Eigen::MatrixXd* rigid) {
  const int n_rigid = rigid ? static_cast<int>(rigid->cols()) : 0;
  Command eigenpairs = command(CommandKind::eigenpairs);
  eigenpairs.nev = nev, eigenpairs.ncv = ncv, eigenpairs.n_rigid = n_rigid, eigenpairs.value = tolerance;
  broadcast_command(eigenpairs);
  return impl_->eigenpairs(nev, ncv, tolerance, n_rigid, rigid);
}

Eigen::MatrixXd SlepcShiftInvert::solve(const Eigen::MatrixXd& b) const {
  Eigen::MatrixXd x(b.rows(), b.cols());
  if (b.cols() == 0) return x;
  broadcast_command(command(CommandKind::solve, static_cast<int>(b.cols())));
  impl_->solve(static_cast<PetscInt>(b.cols()), b.data(), x.data());
  return x;
}

ResidualSums SlepcShiftInvert::residual_sums(const Eigen::MatrixXd& phi) const {
  const bool kept = phi.rows() == 0 && modes_on_ranks();
  broadcast_command(command(CommandKind::residual_sums, static_cast<int>(phi.cols()), kept ? 1 : 0));
  return impl_->residual_sums(static_cast<PetscInt>(phi.cols()), &phi, kept);
}

Eigen::MatrixXd SlepcShiftInvert::times(int which, const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd y(x.rows(), x.cols());
  if (x.cols() == 0) return y;
  broadcast_command(command(CommandKind::times, static_cast<int>(x.cols()), which));
  impl_->times(which, static_cast<PetscInt>(x.cols()), &x, y.data());
  return y;
}

Eigen::MatrixXd SlepcShiftInvert::stiffness_times(const Eigen::MatrixXd& x) const { return times(0, x); }

Eigen::MatrixXd SlepcShiftInvert::mass_times(const Eigen::MatrixXd& x) const { return times(1, x); }

Eigen::SparseMatrix<double> SlepcShiftInvert::gather(int which) const {
  Eigen::SparseMatrix<double> out;
  broadcast_command(command(CommandKind::gather, 0, which));
  impl_->gather(which, &out);
  return out;
}

double SlepcShiftInvert::factor_entries() const { return impl_->factor_entries; }

std::string SlepcShiftInvert::description() {
  return "SLEPc " + std::to_string(SLEPC_VERSION_MAJOR) + "." + std::to_string(SLEPC_VERSION_MINOR) + "." +
         std::to_string(SLEPC_VERSION_SUBMINOR) + " Krylov-Schur shift-invert + " + factor_description();
}

std::string SlepcShiftInvert::factor_description() {
  return "MUMPS Cholesky (PETSc " + std::to_string(PETSC_VERSION_MAJOR) + "." + std::to_string(PETSC_VERSION_MINOR) + "." +
         std::to_string(PETSC_VERSION_SUBMINOR) + ")" + (mpi_ranks() > 1 ? " on " + std::to_string(mpi_ranks()) + " MPI ranks" : "");
}

void run_worker_command(const Command& c) {
  static std::unique_ptr<SlepcShiftInvert::Impl> impl;  // this worker's part of rank 0's solver
  switch (c.kind) {
    case CommandKind::assemble: {
      impl = std::make_unique<SlepcShiftInvert::Impl>();
      std::vector<int> firsts(static_cast<std::size_t>(mpi_ranks()) + 1);
      MPI_Bcast(firsts.data(), mpi_ranks() + 1, MPI_INT, 0, PETSC_COMM_WORLD);
      const int n = firsts.back();
      impl->construct(std::move(firsts), c.value, [n](int first, int count) { return receive_and_assemble(n, first, count); });
      break;
    }
    case CommandKind::factor: {
      bool indefinite = true;
      impl->factor(indefinite);
      break;
    }
    case CommandKind::eigenpairs: impl->eigenpairs(c.nev, c.ncv, c.value, c.n_rigid, nullptr); break;
    case CommandKind::solve: impl->solve(c.columns, nullptr, nullptr); break;
    case CommandKind::residual_sums: impl->residual_sums(c.columns, nullptr, c.which == 1); break;
    case CommandKind::times: impl->times(c.which, c.columns, nullptr, nullptr); break;
    case CommandKind::gather: impl->gather(c.which, nullptr); break;
    case CommandKind::destroy: impl.reset(); break;
    case CommandKind::fit: fit_on_this_rank(c.columns, c.nev == 1); break;
    case CommandKind::distribute: RankDofs::receive(); break;
    case CommandKind::gather_fields: gather_fields_on_this_rank(); break;
    case CommandKind::fit_operator: fit_operator_on_this_rank(); break;
    case CommandKind::reorder_modes:
    case CommandKind::mode_extremes:
    case CommandKind::gather_modes:
    case CommandKind::drop_modes:
    case CommandKind::scatter_modes: run_rank_modes_command(c); break;
    case CommandKind::peak_memory: gather_peak_rss_mb(); break;
    case CommandKind::write_piece: write_piece_on_this_rank(); break;
    case CommandKind::stop: break;
  }
}

}  // namespace gearvib::fem
