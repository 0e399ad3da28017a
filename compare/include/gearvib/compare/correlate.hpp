#pragma once
/// \file
/// Correlating two mode sets on common coordinates (the lumped model against the FE model's
/// fitted body motions): rigid-body modes checked and removed, MAC plain and weighted,
/// cross-orthogonality, pairing by optimal assignment on 1 − MAC with a floor, clusters of
/// close modes compared as subspaces, COMAC, and the verdict per mode.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gearvib::compare {

/// One model's modes on the common coordinates.
struct ModeSet {
  Eigen::VectorXd frequencies_hz;  ///< ascending, the rigid-body modes first (at ~0)
  Eigen::MatrixXd shapes;          ///< coordinates × modes
  int n_rigid = 0;
};

struct CorrelationOptions {
  double mac_floor = 0.9;          ///< weighted MAC a pair needs
  double tolerance = 0.03;         ///< |f_FE − f_lumped| / f_FE a pair may have (the paper's ±3 %)
  double cluster_gap = 0.02;       ///< relative gap below which neighbouring modes form a cluster
  /// Lumped modes above this are outside the band (0: up to the highest FE mode / (1 + tolerance)).
  double band_max_hz = 0.0;
};

/// One lumped mode in the band and what happened to it.
struct PairResult {
  int lumped = -1;            ///< flexible-mode index of the lumped set (0 = first flexible)
  int fe = -1;                ///< flexible-mode index of the FE partner, −1 when none
  double lumped_hz = 0.0, fe_hz = 0.0;
  double delta = 0.0;         ///< (f_lumped − f_FE) / f_FE
  double mac = 0.0, weighted_mac = 0.0, cross_orthogonality = 0.0;
  int cluster = -1;           ///< index into Correlation::clusters when the mode is in one (size ≥ 2)
  double subspace_mac = 0.0;  ///< least squared principal cosine of its cluster, when in one
  bool pass = false;
  std::string reason;         ///< why it failed, "" when it passed
};

/// A cluster of close lumped modes compared with the FE modes paired to it as subspaces.
struct Cluster {
  std::vector<int> lumped, fe;       ///< flexible-mode indices
  Eigen::VectorXd principal_cosines;  ///< descending
};

struct Correlation {
  int lumped_rigid = 0, fe_rigid = 0;
  bool rigid_counts_agree = false;
  Eigen::MatrixXd mac, weighted_mac, cross_orthogonality;  ///< lumped flexible × FE flexible
  std::vector<PairResult> pairs;   ///< one per lumped mode in the band
  std::vector<int> unpaired_fe;    ///< FE flexible modes in the band with no lumped partner
  std::vector<Cluster> clusters;
  Eigen::VectorXd comac;           ///< per coordinate over the passing pairs
  double band_max_hz = 0.0;
  bool pass = false;               ///< rigid counts agree and every lumped mode in the band passes
  std::string summary;             ///< one sentence
};

/// Correlates `lumped` with `fe` using the weight `w` (the lumped mass matrix on the common
/// coordinates, n × n) for the weighted MAC and the cross-orthogonality (both sets are scaled
/// to wᵀ-unit length for it). Throws std::invalid_argument when the coordinate counts differ.
Correlation correlate(const ModeSet& lumped, const ModeSet& fe, const Eigen::MatrixXd& w,
                      const CorrelationOptions& options = {});

}  // namespace gearvib::compare
