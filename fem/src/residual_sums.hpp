#pragma once
// The sums of the accuracy bounds over the rows of K and M that one process holds (private
// header): all of them on one process, a block of rows on each rank under MPI
// (SlepcShiftInvert::residual_sums). One kernel for both, so that the bounds, the residuals and
// the M-orthogonality of a run on K ranks are those of one process, up to the order in which
// the ranks' partial sums are added.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace gearvib::fem {

/// What the eigenvalue bounds and the accuracy checks need of each computed mode φⱼ, with
/// rⱼ = K φⱼ − ρⱼ M φⱼ formed in long double and rounded to double (docs/stability.md).
struct ResidualSums {
  Eigen::VectorXd rho;        ///< Rayleigh quotients φᵀKφ / φᵀMφ (long-double sums)
  Eigen::VectorXd x_m_x;      ///< φᵀMφ
  Eigen::VectorXd abs_k;      ///< Σ |K_ik φ_i φ_k|, for the rounding of ρ
  Eigen::VectorXd abs_m;      ///< Σ |M_ik φ_i φ_k|
  Eigen::VectorXd r_r;        ///< |r|²
  Eigen::VectorXd k_k;        ///< |K φ|² (the residual of a deflated rigid-body mode, whose λ is 0)
  Eigen::VectorXd r_z;        ///< rᵀ (K − σM)⁻¹ r
  Eigen::VectorXd x_x;        ///< |φ|², for modes no process holds whole (rank_modes.hpp)
  Eigen::MatrixXd phi_m_phi;  ///< Φᵀ M Φ
  double row_nnz = 1;         ///< most entries in one row of K

  void resize(int modes) {
    for (Eigen::VectorXd* v : {&rho, &x_m_x, &abs_k, &abs_m, &r_r, &k_k, &r_z, &x_x}) v->setZero(modes);
    phi_m_phi.setZero(modes, modes);
  }
};

/// The modes as one process sees them: its rows [first, first + local.rows()) of the n, and the
/// rows outside them that its rows of K and M reach (`ghost_rows`, ascending, with their values
/// `ghost`). On one process `local` is every row and there are no ghosts.
struct ModeRows {
  using Block = Eigen::Ref<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  ModeRows(Block l, Eigen::Index f, Eigen::Index all) : local(l), first(f), n(all) {}
  Block local;
  Eigen::Index first = 0, n = 0;
  std::vector<int> ghost_rows;
  Eigen::MatrixXd ghost;
};

/// The sums over the rows [first, first + count) of K and M that `phi` holds (ModeRows).
/// - `row(a, k, visit)` calls visit(column, value) for each entry of row k of matrix a (0: K,
///   1: M), columns ascending;
/// - `for_groups(groups, body)` runs body(g) for each group of four modes, in any order and on
///   any threads, when `reduce` needs no collective call;
/// - `reduce(values, count)` sums `count` long doubles over the processes in place (nothing on
///   one process), once per group in ascending order: φᵀKφ and φᵀMφ, which r needs;
/// - `solve(r)` is (K − σM)⁻¹ r for the same rows.
/// The other sums are this process's part; the caller adds them over the processes.
template <typename Row, typename ForGroups, typename Reduce, typename Solve>
ResidualSums residual_sums(const ModeRows& phi, const Row& row, const ForGroups& for_groups, const Reduce& reduce, const Solve& solve) {
  using Long = long double;
  const Eigen::Index first = phi.first, count = phi.local.rows(), n = phi.n;
  const int n_modes = static_cast<int>(phi.local.cols());
  ResidualSums s;
  s.resize(n_modes);
  Eigen::MatrixXd r(count, n_modes);
  for (Eigen::Index k = 0; k < count; ++k) {
    int entries = 0;
    row(0, first + k, [&](Eigen::Index, double) { ++entries; });
    s.row_nnz = std::max(s.row_nnz, static_cast<double>(entries));
  }
  // Four modes per pass over K and M (one read of the matrices for four products).
  constexpr int kGroup = 4;
  const int groups = (n_modes + kGroup - 1) / kGroup;
  for_groups(groups, [&](int group) {
    std::vector<Long> kx(static_cast<std::size_t>(kGroup * count)), mx(kx.size());
    // the group's modes interleaved, so that one row's kGroup entries share a cache line
    std::vector<double> x4(static_cast<std::size_t>(kGroup * n), 0.0);
    const int j0 = group * kGroup, w = std::min(kGroup, n_modes - j0);
    for (Eigen::Index i = 0; i < count; ++i)
      for (int t = 0; t < w; ++t) x4[static_cast<std::size_t>(kGroup * (first + i) + t)] = phi.local(i, j0 + t);
    for (std::size_t g = 0; g < phi.ghost_rows.size(); ++g)
      for (int t = 0; t < w; ++t)
        x4[static_cast<std::size_t>(kGroup * phi.ghost_rows[g] + t)] = phi.ghost(static_cast<Eigen::Index>(g), j0 + t);
    double abs_k[kGroup] = {}, abs_m[kGroup] = {};
    // Each row's entries against x, summed in a register in ascending column order.
    const auto product = [&](int a, std::vector<Long>& y, double* abs) {
      for (Eigen::Index k = 0; k < count; ++k) {
        const double* xk = &x4[static_cast<std::size_t>(kGroup * (first + k))];
        Long sum[kGroup] = {};
        row(a, first + k, [&](Eigen::Index column, double v) {
          const double* xr = &x4[kGroup * static_cast<std::size_t>(column)];
          for (int t = 0; t < kGroup; ++t) {
            sum[t] += static_cast<Long>(v) * static_cast<Long>(xr[t]);
            abs[t] += std::abs(v * xk[t] * xr[t]);
          }
        });
        for (int t = 0; t < kGroup; ++t) y[static_cast<std::size_t>(kGroup * k + t)] = sum[t];
      }
    };
    product(0, kx, abs_k);
    product(1, mx, abs_m);
    // Φᵀ M φ of the group's modes, here: M φ is not held for every mode through the solve
    Eigen::MatrixXd m_phi(count, w);
    for (int t = 0; t < w; ++t)
      for (Eigen::Index i = 0; i < count; ++i) m_phi(i, t) = static_cast<double>(mx[static_cast<std::size_t>(kGroup * i + t)]);
    s.phi_m_phi.middleCols(j0, w) = phi.local.transpose() * m_phi;
    m_phi.resize(0, 0);
    Long quotients[2 * kGroup] = {};  // φᵀKφ, then φᵀMφ, of the group's modes
    for (int t = 0; t < w; ++t)
      for (Eigen::Index i = 0; i < count; ++i) {
        const Long x = phi.local(i, j0 + t);
        quotients[t] += x * kx[static_cast<std::size_t>(kGroup * i + t)];
        quotients[kGroup + t] += x * mx[static_cast<std::size_t>(kGroup * i + t)];
      }
    reduce(quotients, 2 * kGroup);
    for (int t = 0; t < w; ++t) {
      const int j = j0 + t;
      const Long q = quotients[t] / quotients[kGroup + t];
      double r_r = 0.0, k_k = 0.0;
      for (Eigen::Index i = 0; i < count; ++i) {
        const Long k_x = kx[static_cast<std::size_t>(kGroup * i + t)], m_x = mx[static_cast<std::size_t>(kGroup * i + t)];
        r(i, j) = static_cast<double>(k_x - q * m_x);
        r_r += r(i, j) * r(i, j);
        k_k += static_cast<double>(k_x) * static_cast<double>(k_x);
      }
      s.rho(j) = static_cast<double>(q);
      s.x_m_x(j) = static_cast<double>(quotients[kGroup + t]);
      s.abs_k(j) = abs_k[t], s.abs_m(j) = abs_m[t], s.r_r(j) = r_r, s.k_k(j) = k_k;
      s.x_x(j) = phi.local.col(j).squaredNorm();
    }
  });
  const Eigen::MatrixXd z = solve(r);
  for (int j = 0; j < n_modes; ++j) s.r_z(j) = r.col(j).dot(z.col(j));
  return s;
}

}  // namespace gearvib::fem
