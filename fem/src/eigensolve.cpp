// The plan of the iterative eigen-solve, the dense solve, and the choice among the iterative
// eigensolvers on one factor (eigensolvers.hpp).
#include <algorithm>

#include "block_lanczos.hpp"
#include "solved_coordinates.hpp"
#include "eigensolvers.hpp"
#include "pencil.hpp"
#include "slepc_eigensolver.hpp"
#include "gearvib/core/format.hpp"

namespace gearvib::fem {

IterationPlan plan_iteration(const Problem& problem, const SolvedCoordinates& dofs, const std::function<Eigen::MatrixXd()>& rigid_motions,
                             const Pencil& pencil, const SolveOptions& options, Solution& s) {
  IterationPlan plan;
  const bool deflate = options.deflate_rigid_bodies && problem.references.empty() && !problem.clamped && dofs.n_extra == 0 &&
                       dofs.n_constrained() == 0;
  if (deflate) {  // M-orthonormal: R L⁻ᵀ with L Lᵀ = Rᵀ M R
    plan.rigid = rigid_motions();
    const Eigen::MatrixXd gram = plan.rigid.transpose() * pencil.mass_times(plan.rigid);
    const Eigen::MatrixXd l = gram.llt().matrixL();
    plan.rigid = l.triangularView<Eigen::Lower>().solve(plan.rigid.transpose()).transpose();
    plan.m_rigid = pencil.mass_times(plan.rigid);
    s.rigid_deflated = true;
    s.rigid_residual = pencil.stiffness_times(plan.rigid).norm() / (pencil.k_norm * plan.rigid.norm());
  }
  const int n = dofs.n;
  const int n_deflated = static_cast<int>(plan.rigid.cols());
  const int margin = std::max(4, options.modes / 5);
  const int expected_rigid = std::max(problem.expected_rigid, 0);
  plan.nev = std::min((deflate ? 0 : expected_rigid) + options.modes + margin, n - 2 - n_deflated);
  plan.ncv = std::min(n - 1 - n_deflated, std::max(2 * plan.nev + 1, plan.nev + 20));
  plan.nev = std::min(plan.nev, plan.ncv - 1);
  s.n_requested = plan.nev;
  s.n_asked = options.modes;
  return plan;
}

RitzPairs dense_modes(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m) {
  RitzPairs out;
  out.solver = "Eigen dense generalized symmetric solver (all modes)";
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(k, m);
  if (dense.info() != Eigen::Success) {
    out.message = "the dense eigen-solve failed (M not positive definite?)";
    return out;
  }
  out.status = EigenStatus::converged;
  out.lambda = dense.eigenvalues();
  out.vectors = dense.eigenvectors();
  out.n_converged = static_cast<int>(k.rows());
  out.detail = std::to_string(k.rows()) + " modes";
  return out;
}

namespace {

/// The thick-restart block Lanczos (block_lanczos.hpp), or Spectra's single-vector Lanczos after
/// it where its basis rounds too coarsely or it does not converge.
RitzPairs block_then_spectra(const ShiftedFactor& factor, const Eigen::SparseMatrix<double>& m, double sigma, const IterationPlan& plan,
                             const SolveOptions& options, const std::function<void(const std::string&)>& say) {
  const bool deflate = plan.rigid.cols() > 0;
  BlockLanczosOptions bo;
  bo.nev = plan.nev;
  bo.block = options.block_size;
  // A basis of about 3 nev: on n = 2 (41 modes, 170k coordinates, 8 per block) 91 vectors
  // restarted 4 times, 130 once and 4.9 s against 5.4 s (docs/benchmarks.md).
  bo.max_basis = std::max(plan.ncv + options.block_size, 3 * plan.nev + options.block_size);
  bo.tolerance = kLanczosTolerance;
  int said = 0;
  bo.progress = [&](int solves) {
    if (solves >= said + 50 && say) say("block lanczos: " + std::to_string(said = solves) + " solves");
  };
  const auto solve = [&](const Eigen::MatrixXd& b) -> Eigen::MatrixXd { return factor.solve(b); };
  BlockLanczosResult r = block_lanczos(solve, m, sigma, bo, deflate ? &plan.rigid : nullptr, deflate ? &plan.m_rigid : nullptr);
  RitzPairs out;
  out.solver = "thick-restart block Lanczos (" + std::to_string(options.block_size) + " right-hand sides per solve) + " + factor.name();
  out.n_converged = r.n_converged;
  out.n_solves = r.n_solves;
  out.detail = std::to_string(r.n_solves) + " solves in " + std::to_string(r.n_block_solves) + " blocks, " +
               std::to_string(r.n_restarts) + " restarts";
  // The block basis rounds at u θ_max (see block_lanczos): when the wanted θ = 1/(λ − σ) span
  // more than 1e8, as with a shift next to the rigid-body modes, the lowest modes keep too few
  // digits there, and Spectra's single-vector Lanczos solves it again.
  const double spread = r.lambda.size() > 0 ? (r.lambda.maxCoeff() - sigma) / (r.lambda.minCoeff() - sigma) : 0.0;
  if (r.converged && spread <= 1e8) {
    out.status = EigenStatus::converged;
    out.lambda = r.lambda;
    out.vectors = std::move(r.vectors);
    return out;
  }
  RitzPairs again = spectra_lanczos(factor, m, sigma, plan, say);
  again.n_solves += out.n_solves;
  again.detail = out.detail +
                 (r.converged ? ", eigenvalues 1/(lambda - sigma) spread " + io::format("%.2g", spread) : std::string(", not converged")) +
                 "; then " + again.detail;
  if (again.status == EigenStatus::converged)
    again.solver += " (after the block Lanczos: " + std::string(r.converged ? "spread of 1/(lambda - sigma) above 1e8" : "not converged") + ")";
  return again;
}

/// SLEPc's Krylov–Schur on MUMPS's factor (slepc_eigensolver.hpp).
RitzPairs krylov_schur(SlepcShiftInvert& slepc, const IterationPlan& plan) {
  RitzPairs out;
  out.solver = SlepcShiftInvert::description();
  SlepcResult r = slepc.eigenpairs(plan.nev, plan.ncv, kLanczosTolerance, plan.rigid.cols() > 0 ? &plan.rigid : nullptr);
  out.n_converged = std::min(r.n_converged, plan.nev);
  out.n_solves = r.n_solves;
  if (!r.converged) {
    out.status = EigenStatus::not_converged;
    out.message = "SLEPc's Krylov-Schur converged " + std::to_string(r.n_converged) + " of " + std::to_string(plan.nev) + " modes in " +
                  std::to_string(r.n_restarts) + " restarts (" + r.reason + ")";
    return out;
  }
  out.status = EigenStatus::converged;
  out.lambda = r.lambda;
  out.vectors = std::move(r.vectors);  // M-normalized, in a product of the PETSc copy of M
  out.detail = "SLEPc Krylov-Schur: " + std::to_string(r.n_solves) + " solves, " + std::to_string(r.n_restarts) + " restarts";
  return out;
}

}  // namespace

RitzPairs iterate(SolveOptions::Eigensolver solver, const ShiftedFactor& factor, Pencil& pencil, double sigma, const IterationPlan& plan,
                  const SolveOptions& options, const std::function<void(const std::string&)>& say) {
  using Eigensolver = SolveOptions::Eigensolver;
  RitzPairs out;
  if (solver == Eigensolver::slepc) {
    SlepcShiftInvert* slepc = factor.slepc();
    if (!slepc) throw std::logic_error("iterate: SLEPc's Krylov-Schur needs MUMPS's factor");
    out = krylov_schur(*slepc, plan);
  } else {
    pencil.gather_mass();  // block, lanczos: their basis is on rank 0 and orthogonalized in M there
    out = solver == Eigensolver::block ? block_then_spectra(factor, pencil.M(), sigma, plan, options, say)
                                       : spectra_lanczos(factor, pencil.M(), sigma, plan, say);
  }
  const auto n_deflated = plan.rigid.cols();
  if (out.status != EigenStatus::converged || n_deflated == 0) return out;
  // The deflated rigid-body modes (λ = 0) go before the iterated ones.
  Eigen::VectorXd all_lambda(n_deflated + out.lambda.size());
  all_lambda << Eigen::VectorXd::Zero(n_deflated), out.lambda;
  out.lambda = std::move(all_lambda);
  if (out.vectors.rows() == 0) {  // kept on the ranks, the rigid-body modes first (rank_modes.hpp)
    out.vectors.resize(0, out.lambda.size());
    return out;
  }
  Eigen::MatrixXd all_phi(plan.rigid.rows(), n_deflated + out.vectors.cols());
  all_phi << plan.rigid, out.vectors;
  out.vectors = std::move(all_phi);
  return out;
}

}  // namespace gearvib::fem
