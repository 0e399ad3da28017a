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
  /// Per mode (rigid ones included): the least share of a body's kinetic energy that its fitted
  /// rigid motion carries (an FE mode's gear bodies); empty: every body moves rigidly.
  Eigen::VectorXd rigidity;
};

struct CorrelationOptions {
  double mac_floor = 0.9;          ///< weighted MAC a pair needs
  double tolerance = 0.03;         ///< |f_FE − f_lumped| / f_FE a pair may have (the paper's ±3 %)
  double cluster_gap = 0.02;       ///< relative gap below which neighbouring modes form a cluster
  /// Lumped modes above this are outside the band (0: every lumped flexible mode is in it).
  double band_max_hz = 0.0;
  /// Lumped modes below this are outside the band (0: none).
  double band_min_hz = 0.0;
  /// A mode of the second set whose ModeSet::rigidity is below this cannot be a partner on MAC
  /// alone: a disc mode's fitted rigid motion can match a rigid-body mode's shape exactly.
  double min_rigidity = 0.5;
};

/// One lumped mode in the band and what happened to it.
struct PairResult {
  int lumped = -1;            ///< flexible-mode index of the lumped set (0 = first flexible)
  int fe = -1;                ///< flexible-mode index of the FE partner, −1 when none
  /// The FE partner, or else the FE flexible mode of largest weighted MAC (−1: no FE flexible
  /// mode): the mode a failed pair is explained and drawn against.
  int nearest_fe = -1;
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
  std::vector<PairResult> pairs;   ///< one per lumped mode in the band that the FE modes reach
  std::vector<int> unpaired_fe;    ///< FE flexible modes in the band with no lumped partner
  /// Per unpaired FE mode: the lumped flexible mode of largest weighted MAC (−1: none).
  std::vector<int> unpaired_nearest_lumped;
  /// Lumped flexible modes in the band above reach_hz: the FE modes stop before them, so they
  /// are not checked, and the verdict fails.
  std::vector<int> not_checked;
  std::vector<int> outside_band;   ///< lumped flexible modes below band_min_hz or above band_max_hz (listed, not judged)
  double reach_hz = 0.0;           ///< highest FE flexible mode / (1 + tolerance)
  std::vector<Cluster> clusters;
  Eigen::VectorXd comac;           ///< per coordinate over the passing pairs
  double band_max_hz = 0.0;
  double band_min_hz = 0.0;        ///< the lowest judged lumped mode's bound (0: from the first)
  /// Rigid counts agree and every lumped mode in the band was checked and passes.
  bool pass = false;
  std::string summary;             ///< one sentence
};

/// What pair_modes() needs: the floor and the cluster gap of CorrelationOptions.
struct PairingOptions {
  double mac_floor = 0.9;     ///< weighted MAC (or subspace MAC, in a cluster) a partner needs
  double cluster_gap = 0.02;  ///< relative gap below which neighbouring modes of `a` form a cluster
  double min_rigidity = 0.0;  ///< as CorrelationOptions::min_rigidity
  /// Adds this × |ln(f_b / f_a)| to a candidate's cost 1 − MAC: where shapes are compared on a
  /// subset of the coordinates, a mode a decade away can match them as well as the same mode.
  double frequency_weight = 0.0;
};

/// Each flexible mode of one set and its partner in another, by shape alone.
struct ModePairing {
  std::vector<int> partner;  ///< per flexible mode of `a`: flexible-mode index in `b`, −1 when none
  /// per flexible mode of `a`: the weighted MAC of the mode of `b` assigned to it, or in a cluster
  /// the larger of that and the cluster's subspace MAC; also when it fell below the floor (then
  /// `partner` is −1); 0 when none was assigned
  std::vector<double> mac;
};

/// Pairs every flexible mode of `a` with one of `b` as correlate() pairs them (optimal
/// assignment on 1 − weighted MAC, clusters of close modes of `a` compared as subspaces), with no
/// band and no frequency criterion: a partner needs only the MAC floor. For matching the runs of
/// one model against each other (a convergence ladder). Throws std::invalid_argument when the
/// coordinate counts differ.
ModePairing pair_modes(const ModeSet& a, const ModeSet& b, const Eigen::MatrixXd& w, const PairingOptions& options = {});

/// Correlates `lumped` with `fe` using the weight `w` (the lumped mass matrix on the common
/// coordinates, n × n) for the weighted MAC and the cross-orthogonality (both sets are scaled
/// to wᵀ-unit length for it). Throws std::invalid_argument when the coordinate counts differ.
Correlation correlate(const ModeSet& lumped, const ModeSet& fe, const Eigen::MatrixXd& w,
                      const CorrelationOptions& options = {});

}  // namespace gearvib::compare
