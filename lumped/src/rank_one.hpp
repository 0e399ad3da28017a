#pragma once
// The modes of K0 + k v vᵀ against a diagonal M from those of K0 (private header): the
// symmetric rank-one eigenvalue update, with LAPACK's secular-equation solver. A sweep whose
// inner parameter moves one mesh spring takes its modes this way, in O(n²) per point instead of
// a dense O(n³) solve (docs/benchmarks.md, "The layout map at 2.5 s").

#include <Eigen/Core>

namespace gearvib::lumped {

/// The modes of (K0, M) that updates start from.
struct SpectralBase {
  Eigen::VectorXd eigenvalues;  ///< ω² of K0 against M, ascending
  Eigen::MatrixXd shapes;       ///< their mass-normalised shapes M^{-1/2} U, column per mode
  bool ok = false;              ///< false when the dense solve did not converge
};

/// The dense symmetric solve of M^{-1/2} K0 M^{-1/2} (Eigen), M = diag(mass) > 0.
SpectralBase spectral_base(const Eigen::MatrixXd& k0, const Eigen::VectorXd& mass);

/// The modes of K0 + k v vᵀ: ω² ascending, and for every column g of `probes` the projections
/// gᵀφ_r on the mass-normalised shapes (row r, column g), without forming the shapes.
struct RankOneModes {
  Eigen::VectorXd eigenvalues;
  Eigen::MatrixXd projections;  ///< n × probes.cols()
};

/// Deflates the components of the update that are negligible (‖Δ‖ ≤ 8ε max(|ω²|, k‖v‖²)) and
/// pairs of nearly equal ω² as LAPACK's dlaed2 does, then solves the secular equation for the
/// rest (LAPACK's dlaed4 for each root; the update vector recomputed after Gu and Eisenstat
/// as dlaed9 does, so that the new shapes are orthogonal to working precision). k ≥ 0. Returns
/// false when LAPACK's zero finder fails (the caller then solves K densely).
bool rank_one_modes(const SpectralBase& base, double k, const Eigen::VectorXd& v, const Eigen::MatrixXd& probes,
                    RankOneModes& out);

}  // namespace gearvib::lumped
