#pragma once
// Thick-restart block Lanczos for the lowest modes of K x = λ M x by shift-invert (private header).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace gearvib::fem {

/// The computed modes of block_lanczos(), ascending.
struct BlockLanczosResult {
  Eigen::VectorXd lambda;   ///< rad²/s²
  Eigen::MatrixXd vectors;  ///< M-orthonormal columns
  int n_solves = 0;         ///< right-hand sides solved with the factor (columns, not blocks)
  int n_block_solves = 0;   ///< calls of the factor's solve (blocks)
  int n_restarts = 0;
  int n_converged = 0;      ///< of the nev wanted, at the end
  bool converged = false;
};

struct BlockLanczosOptions {
  int nev = 0;              ///< modes wanted
  int block = 8;            ///< right-hand sides per solve
  int max_basis = 0;        ///< basis size at which it restarts (≥ nev + 2 · block)
  double tolerance = 1e-10; ///< residual of each Ritz pair of T below this times its Ritz value
  int max_restarts = 1000;
  std::function<void(int solves)> progress;  ///< after each block solve
};

/// Block Lanczos on T = (K − σM)⁻¹M, self-adjoint in the M inner product, whose largest
/// eigenvalues θ = 1/(λ − σ) are the pencil's lowest λ above σ. Each step solves one block of
/// `block` right-hand sides with the factor (one pass over it: the supernodal triangular solves
/// become matrix-matrix products, so a block costs a few single solves, not `block` of them),
/// M-orthogonalises the new block against the whole basis (full reorthogonalisation, twice), and
/// projects: H = Vᵀ M T V, its new columns (M V)ᵀ T Q. The residual of a Ritz pair (θ, V y) is the new
/// block's part B y, so convergence costs nothing extra. When the basis is full it restarts from
/// its best Ritz vectors (thick restart: V ← V Y, H ← diag θ). With `rigid` (M-orthonormal
/// columns, m_rigid = M rigid) the operator is deflated, T ← (I − R m_Rᵀ) T.
///
/// `solve(B)` returns (K − σM)⁻¹ B for a dense block B.
template <typename Solve>
BlockLanczosResult block_lanczos(const Solve& solve, const Eigen::SparseMatrix<double>& M, double sigma, const BlockLanczosOptions& o,
                                 const Eigen::MatrixXd* rigid = nullptr, const Eigen::MatrixXd* m_rigid = nullptr) {
  using Eigen::Index;
  using Eigen::MatrixXd;
  const Index n = M.rows();
  const Index max_basis =
      std::min<Index>(n - (rigid ? rigid->cols() : 0), std::max<Index>(o.max_basis, o.nev + 2 * std::max(o.block, 1)));
  // a restart keeps nev + b vectors and appends a block: b ≤ (max_basis − nev) / 2 always fits
  const Index b = std::max<Index>(1, std::min<Index>({static_cast<Index>(o.block), n / 4 + 1, (max_basis - o.nev) / 2}));
  BlockLanczosResult out;
  std::mt19937_64 random(20261215);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto deflate = [&](MatrixXd& x) {
    if (rigid) x.noalias() -= *rigid * (m_rigid->transpose() * x);
  };

  // The basis V and M V, allocated once at their largest; `cols` of them are in use.
  MatrixXd V(n, max_basis), MV(n, max_basis), H(0, 0);
  Index cols = 0;
  // M-orthogonalises x against the basis and within itself; returns the M-orthonormal Q with
  // M Q, and B with x = Q B + (part in the basis). `passes` projections at least ("twice is
  // enough": a residual block has had its first one, T Q − V H(:, new), before it comes here);
  // one more whenever the block's Gram matrix lost more than 4 digits (its directions nearly
  // dependent: orthonormality would keep only u times that condition), at most 4. Directions that vanish (an invariant subspace was found) are replaced
  // by random ones, with zero rows in B.
  const auto orthonormalize = [&](MatrixXd x, int passes, MatrixXd& q, MatrixXd& mq, MatrixXd& coef) {
    const Index k = x.cols();
    coef = MatrixXd::Identity(k, k);
    MatrixXd mx;
    for (int pass = 0; pass < std::max(passes, 1) && pass < 4; ++pass) {
      if (rigid) x.noalias() -= *rigid * (m_rigid->transpose() * x);
      if (cols > 0) x.noalias() -= V.leftCols(cols) * (MV.leftCols(cols).transpose() * x);
      mx = M * x;
      const MatrixXd g = 0.5 * (x.transpose() * mx + mx.transpose() * x);
      Eigen::SelfAdjointEigenSolver<MatrixXd> eig(g);
      const Eigen::VectorXd s = eig.eigenvalues().cwiseMax(0.0);
      const double top = s.maxCoeff();
      MatrixXd scale = MatrixXd::Zero(k, k), root = MatrixXd::Zero(k, k);
      bool replaced = false;
      for (Index j = 0; j < k; ++j) {
        if (top > 0.0 && s(j) > 1e-20 * top) {
          scale(j, j) = 1.0 / std::sqrt(s(j));
          root(j, j) = std::sqrt(s(j));
        } else {
          replaced = true;
        }
      }
      // x = Q (S^½ Uᵀ) with Q = x U S^-½; the products of the passes' factors give B
      const MatrixXd us = eig.eigenvectors() * scale;
      x = x * us;
      mx = mx * us;
      coef = (root * eig.eigenvectors().transpose()) * coef;
      if (replaced) {
        // random columns for the lost directions (zero rows in B), orthonormalised by two more passes
        for (Index j = 0; j < k; ++j)
          if (scale(j, j) == 0.0)
            for (Index i = 0; i < n; ++i) x(i, j) = uniform(random);
        passes = pass + 3;
      } else if (s.minCoeff() < 1e-4 * top) {
        passes = std::max(passes, pass + 2);
      }
    }
    q = std::move(x);
    mq = std::move(mx);
  };

  MatrixXd start(n, b);
  for (Index j = 0; j < b; ++j)
    for (Index i = 0; i < n; ++i) start(i, j) = uniform(random);
  MatrixXd Q, MQ, B;
  orthonormalize(start, 2, Q, MQ, B);

  Eigen::VectorXd theta;
  MatrixXd Y;
  for (;;) {
    const Index old = cols, k = Q.cols();
    V.middleCols(old, k) = Q;
    MV.middleCols(old, k) = MQ;
    cols += k;
    MatrixXd TQ = solve(MQ);
    deflate(TQ);
    out.n_solves += static_cast<int>(k);
    ++out.n_block_solves;
    if (o.progress) o.progress(out.n_solves);
    // H = Vᵀ M T V, its new columns and rows (symmetric in exact arithmetic)
    const MatrixXd h_new = MV.leftCols(cols).transpose() * TQ;
    MatrixXd grown(cols, cols);
    grown.topLeftCorner(old, old) = H;
    grown.rightCols(k) = h_new;
    grown.bottomLeftCorner(k, old) = h_new.topRows(old).transpose();
    grown.bottomRightCorner(k, k) = 0.5 * (h_new.bottomRows(k) + h_new.bottomRows(k).transpose());
    H = grown;
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig(H);
    // descending θ: the lowest λ first
    theta = eig.eigenvalues().reverse();
    Y = eig.eigenvectors().rowwise().reverse();
    // the next block: what T Q adds outside the basis, TQ − V H(:, new) = Q' B'
    MatrixXd next_q, next_mq, next_b;
    orthonormalize(TQ - V.leftCols(cols) * h_new, 1, next_q, next_mq, next_b);
    const Index nev = std::min<Index>(o.nev, theta.size());
    // Converged: a residual below tolerance × θ, or at the rounding floor that the largest θ
    // sets (4 u θ_max: the products with a basis holding θ_max's directions round at that
    // level, so a shift next to the rigid-body modes, θ_max/θ = 1e9, could never converge).
    out.n_converged = 0;
    const double floor = 4.0 * std::numeric_limits<double>::epsilon() * std::abs(theta(0));
    for (Index j = 0; j < nev; ++j) {
      const double residual = (next_b * Y.col(j).tail(k)).norm();
      if (residual <= std::max(o.tolerance * std::abs(theta(j)), floor)) ++out.n_converged;
    }
    if (out.n_converged == nev && nev == o.nev) {
      out.converged = true;
      break;
    }
    if (cols + next_q.cols() > max_basis) {
      if (out.n_restarts >= o.max_restarts) break;
      ++out.n_restarts;
      const Index keep = std::min<Index>(cols, o.nev + std::max<Index>(b, (max_basis - o.nev - b) / 2));
      const MatrixXd y = Y.leftCols(keep);
      V.leftCols(keep) = V.leftCols(cols) * y;
      MV.leftCols(keep) = MV.leftCols(cols) * y;
      H = theta.head(keep).asDiagonal();
      Y = MatrixXd::Identity(keep, keep);
      cols = keep;
    }
    Q = next_q;
    MQ = next_mq;
  }
  const Index nev = std::min<Index>(o.nev, theta.size());
  out.lambda.resize(nev);
  // descending θ is ascending λ = σ + 1/θ
  for (Index j = 0; j < nev; ++j) out.lambda(j) = sigma + 1.0 / theta(j);
  out.vectors = V.leftCols(cols) * Y.leftCols(nev);
  return out;
}

}  // namespace gearvib::fem
