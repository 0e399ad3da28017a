// The symmetric rank-one eigenvalue update (rank_one.hpp).
#include "rank_one.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <Eigen/Eigenvalues>

extern "C" {
// LAPACK: the i-th root λ of the secular equation 1 + ρ Σ z_j² / (d_j − λ) = 0 (d ascending,
// ‖z‖ = 1, ρ > 0), with delta_j = d_j − λ, computed without cancellation.
void dlaed4_(const int* n, const int* i, const double* d, const double* z, double* delta, const double* rho,
             double* lambda, int* info);
}

namespace gearvib::lumped {

SpectralBase spectral_base(const Eigen::MatrixXd& k0, const Eigen::VectorXd& mass) {
  SpectralBase base;
  const Eigen::VectorXd scale = mass.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd a = scale.asDiagonal() * k0 * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a, Eigen::ComputeEigenvectors);
  if (solver.info() != Eigen::Success) return base;
  base.eigenvalues = solver.eigenvalues();
  base.shapes = scale.asDiagonal() * solver.eigenvectors();
  base.ok = true;
  return base;
}

bool rank_one_modes(const SpectralBase& base, double k, const Eigen::VectorXd& v, const Eigen::MatrixXd& probes,
                    RankOneModes& out) {
  const int n = static_cast<int>(base.eigenvalues.size());
  // In the base's modal coordinates the update is k w wᵀ with w = Φ0ᵀ v, and each probe g
  // has the coordinates x = Φ0ᵀ g: a new shape Φ0 y gives gᵀφ = xᵀ y.
  Eigen::VectorXd w = base.shapes.transpose() * v;
  Eigen::MatrixXd x = base.shapes.transpose() * probes;  // n × probes
  Eigen::VectorXd d = base.eigenvalues;
  const double norm = w.norm();
  if (!(k > 0.0) || norm == 0.0) {
    out.eigenvalues = d;
    out.projections = x;
    return true;
  }
  out.eigenvalues.resize(n);  // every row is written below
  out.projections.resize(n, x.cols());
  Eigen::VectorXd z = w / norm;
  const double rho = k * norm * norm;
  const double tol = 8.0 * std::numeric_limits<double>::epsilon() * std::max(d.cwiseAbs().maxCoeff(), rho * z.cwiseAbs().maxCoeff());

  // Deflation (as dlaed2): a component the update hardly touches keeps its mode; of two modes
  // closer than the tolerance, the pair is rotated so that the update touches only one.
  std::vector<int> kept, deflated;
  int previous = -1;
  for (int j = 0; j < n; ++j) {
    if (rho * std::abs(z(j)) <= tol) {
      deflated.push_back(j);
      continue;
    }
    if (previous < 0) {
      previous = j;
      continue;
    }
    const double tau = std::hypot(z(previous), z(j));
    const double c = z(j) / tau, s = -z(previous) / tau, t = d(j) - d(previous);
    if (std::abs(t * c * s) <= tol) {
      z(j) = tau;
      z(previous) = 0.0;
      for (Eigen::Index col = 0; col < x.cols(); ++col) {
        const double xp = x(previous, col), xj = x(j, col);
        x(previous, col) = c * xp + s * xj;
        x(j, col) = c * xj - s * xp;
      }
      const double dp = d(previous) * c * c + d(j) * s * s;
      d(j) = d(previous) * s * s + d(j) * c * c;
      d(previous) = dp;
      deflated.push_back(previous);
    } else {
      kept.push_back(previous);
    }
    previous = j;
  }
  if (previous >= 0) kept.push_back(previous);

  const int kk = static_cast<int>(kept.size());
  thread_local std::vector<double> lambda, poles, weights, delta, vectors;
  lambda.resize(static_cast<std::size_t>(kk));
  poles.resize(static_cast<std::size_t>(kk));
  weights.resize(static_cast<std::size_t>(kk));
  delta.resize(static_cast<std::size_t>(kk) * kk);  // column j: d_i − λ_j
  vectors.resize(static_cast<std::size_t>(kk) * kk);
  double kept_norm = 0.0;
  for (int a = 0; a < kk; ++a) kept_norm += z(kept[a]) * z(kept[a]);
  kept_norm = std::sqrt(kept_norm);
  for (int a = 0; a < kk; ++a) poles[a] = d(kept[a]), weights[a] = z(kept[a]) / kept_norm;
  const double rho_kept = rho * kept_norm * kept_norm;
  for (int j = 0; j < kk; ++j) {
    const int root = j + 1;
    int info = 0;
    dlaed4_(&kk, &root, poles.data(), weights.data(), delta.data() + static_cast<std::size_t>(j) * kk, &rho_kept,
            &lambda[j], &info);
    if (info != 0) return false;
  }
  auto dl = [&](int i, int j) { return delta[static_cast<std::size_t>(j) * kk + i]; };
  if (kk <= 2) {
    // dlaed4 returns the normalised eigenvector itself for one or two poles
    vectors = delta;
  } else {
    // The update vector that the computed roots belong to exactly (Gu and Eisenstat, as
    // LAPACK's dlaed9): ŵ_i² = −Π_j (d_i − λ_j) / Π_{j≠i} (d_i − d_j), with the signs of w; the
    // vectors (d_i − λ_j)⁻¹ ŵ_i are then orthogonal to working precision.
    for (int i = 0; i < kk; ++i) {
      double product = dl(i, i);
      for (int j = 0; j < kk; ++j)
        if (j != i) product *= dl(i, j) / (poles[i] - poles[j]);
      weights[i] = std::copysign(std::sqrt(-product), weights[i]);
    }
    for (int j = 0; j < kk; ++j) {
      double* y = vectors.data() + static_cast<std::size_t>(j) * kk;
      double norm2 = 0.0;
      for (int i = 0; i < kk; ++i) y[i] = weights[i] / dl(i, j), norm2 += y[i] * y[i];
      const double inverse = 1.0 / std::sqrt(norm2);
      for (int i = 0; i < kk; ++i) y[i] *= inverse;
    }
  }

  // The new modes, ascending: the roots with their vectors, and the deflated ones as they were.
  struct Mode {
    double value;
    int root;   // index into the roots, or −1
    int index;  // the deflated base mode
  };
  std::vector<Mode> modes;
  modes.reserve(static_cast<std::size_t>(n));
  for (int a = 0; a < kk; ++a) modes.push_back({lambda[a], a, -1});
  for (int j : deflated) modes.push_back({d(j), -1, j});
  std::stable_sort(modes.begin(), modes.end(), [](const Mode& p, const Mode& q) { return p.value < q.value; });
  for (int r = 0; r < n; ++r) {
    const Mode& m = modes[static_cast<std::size_t>(r)];
    out.eigenvalues(r) = m.value;
    if (m.root < 0) {
      out.projections.row(r) = x.row(m.index);
      continue;
    }
    const double* y = vectors.data() + static_cast<std::size_t>(m.root) * kk;
    for (Eigen::Index col = 0; col < x.cols(); ++col) {
      double sum = 0.0;
      for (int a = 0; a < kk; ++a) sum += y[a] * x(kept[a], col);
      out.projections(r, col) = sum;
    }
  }
  return true;
}

}  // namespace gearvib::lumped
