#include "gearvib/compare/correlate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/SVD>

#include "gearvib/compare/assignment.hpp"
#include "gearvib/compare/mac.hpp"
#include "gearvib/compare/subspace.hpp"
#include "gearvib/core/format.hpp"

namespace gearvib::compare {

namespace {

/// Columns scaled to unit length in the w inner product (zero columns stay zero).
Eigen::MatrixXd w_normalised(const Eigen::MatrixXd& a, const Eigen::MatrixXd& w) {
  Eigen::MatrixXd out = a;
  for (int j = 0; j < a.cols(); ++j) {
    const double n2 = a.col(j).dot(w * a.col(j));
    if (n2 > 0.0) out.col(j) /= std::sqrt(n2);
  }
  return out;
}

/// The flexible modes of both sets, w-normalised, and their frequencies.
struct Flexible {
  Eigen::MatrixXd l, f;
  Eigen::VectorXd fl, ff;
  Eigen::VectorXd rf;  ///< ModeSet::rigidity of b's flexible modes (1 without it)
  int nl = 0, nf = 0;
};
/// Refuses what would give a NaN verdict: a set without flexible modes, a shape or frequency
/// that is not finite, a flexible shape of zero weighted length (mode numbers count the rigid
/// ones, 1-based).
void check_set(const ModeSet& s, const std::string& name, const Eigen::MatrixXd& w) {
  if (s.frequencies_hz.size() != s.shapes.cols() || s.n_rigid < 0 || s.n_rigid > s.shapes.cols())
    throw std::invalid_argument("correlate: the " + name + " set's frequencies, shapes and rigid count disagree");
  if (s.shapes.cols() - s.n_rigid < 1) throw std::invalid_argument("correlate: the " + name + " set has no flexible modes");
  for (Eigen::Index j = s.n_rigid; j < s.shapes.cols(); ++j) {
    const std::string mode = "correlate: mode " + std::to_string(j + 1) + " of the " + name + " set";
    if (!s.shapes.col(j).allFinite() || !std::isfinite(s.frequencies_hz(j))) throw std::invalid_argument(mode + " is not finite");
    if (!(s.shapes.col(j).dot(w * s.shapes.col(j)) > 0.0))
      throw std::invalid_argument(mode + " has a zero shape (no motion on any coordinate the weight counts)");
  }
}

Flexible flexible(const ModeSet& a, const ModeSet& b, const Eigen::MatrixXd& w, const std::string& a_name,
                  const std::string& b_name) {
  if (a.shapes.rows() != b.shapes.rows() || w.rows() != a.shapes.rows() || w.cols() != w.rows())
    throw std::invalid_argument("correlate: the mode sets and the weight need the same coordinates");
  if (!w.allFinite() || (w.diagonal().array() < 0.0).any() || !(w.diagonal().sum() > 0.0))
    throw std::invalid_argument("correlate: the weight (the lumped masses) must be finite, non-negative and not all zero");
  check_set(a, a_name, w);
  check_set(b, b_name, w);
  Flexible x;
  x.nl = static_cast<int>(a.shapes.cols()) - a.n_rigid;
  x.nf = static_cast<int>(b.shapes.cols()) - b.n_rigid;
  x.l = w_normalised(a.shapes.rightCols(std::max(x.nl, 0)), w);
  x.f = w_normalised(b.shapes.rightCols(std::max(x.nf, 0)), w);
  x.fl = a.frequencies_hz.tail(std::max(x.nl, 0));
  x.ff = b.frequencies_hz.tail(std::max(x.nf, 0));
  x.rf = b.rigidity.size() == b.shapes.cols() ? Eigen::VectorXd(b.rigidity.tail(std::max(x.nf, 0)))
                                                : Eigen::VectorXd::Ones(std::max(x.nf, 0));
  return x;
}

/// Partner of each mode `band[i]` of `a`: optimal assignment on 1 − weighted MAC, with a small
/// frequency term that only breaks ties (degenerate pairs); −1 when none is left.
std::vector<int> assign(const Flexible& x, const Eigen::MatrixXd& weighted_mac, const std::vector<int>& band, double min_rigidity,
                        double frequency_weight = 0.0) {
  const int p = static_cast<int>(band.size());
  std::vector<int> partner(static_cast<std::size_t>(p), -1);
  if (p == 0 || x.nf == 0) return partner;
  // Rows: modes of `a` in the band; columns: modes of `b`, padded with never-good dummies.
  const int cols = std::max(x.nf, p);
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(p, cols, 2.0);
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < x.nf; ++j) {
      const double df = std::abs(x.fl(band[i]) - x.ff(j)) / std::max(x.ff(j), 1e-300);
      // a mode of b whose bodies deform is never a partner (as costly as a dummy)
      if (x.rf(j) >= min_rigidity)
        cost(i, j) = 1.0 - weighted_mac(band[i], j) + 1e-3 * std::min(df, 1.0) +
                     frequency_weight * std::abs(std::log(std::max(x.ff(j), 1e-300) / std::max(x.fl(band[i]), 1e-300)));
    }
  const std::vector<int> assignment = min_cost_assignment(cost);
  for (int i = 0; i < p; ++i) partner[i] = assignment[i] < x.nf && x.rf(assignment[i]) >= min_rigidity ? assignment[i] : -1;
  return partner;
}

/// Clusters of close modes of `a` in the band, compared with their partners as subspaces:
/// per band index the cluster (−1 none) and its least squared principal cosine.
struct Clustering {
  std::vector<Cluster> clusters;
  std::vector<int> cluster_of;
  std::vector<double> subspace;
};
Clustering cluster(const Flexible& x, const Eigen::MatrixXd& w, const std::vector<int>& band,
                   const std::vector<int>& partner, double gap) {
  const int p = static_cast<int>(band.size());
  Clustering c;
  c.cluster_of.assign(static_cast<std::size_t>(p), -1);
  c.subspace.assign(static_cast<std::size_t>(p), 0.0);
  Eigen::VectorXd band_hz(p);
  for (int i = 0; i < p; ++i) band_hz(i) = x.fl(band[i]);
  for (const auto& group : clusters(band_hz, gap)) {
    if (group.size() < 2) continue;
    Cluster cl;
    for (int k : group) {
      cl.lumped.push_back(band[k]);
      if (partner[k] >= 0) cl.fe.push_back(partner[k]);
    }
    if (cl.fe.size() == cl.lumped.size()) {
      Eigen::MatrixXd a(x.l.rows(), static_cast<Eigen::Index>(cl.lumped.size())), b(x.f.rows(), static_cast<Eigen::Index>(cl.fe.size()));
      for (std::size_t k = 0; k < cl.lumped.size(); ++k) a.col(static_cast<Eigen::Index>(k)) = x.l.col(cl.lumped[k]);
      for (std::size_t k = 0; k < cl.fe.size(); ++k) b.col(static_cast<Eigen::Index>(k)) = x.f.col(cl.fe[k]);
      try {
        cl.principal_cosines = principal_cosines(a, b, w);
      } catch (const std::invalid_argument&) {
        cl.principal_cosines = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(cl.lumped.size()));
      }
    } else {
      cl.principal_cosines = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(cl.lumped.size()));
    }
    const double least = cl.principal_cosines.size() ? cl.principal_cosines.minCoeff() : 0.0;
    for (int k : group) {
      c.cluster_of[k] = static_cast<int>(c.clusters.size());
      c.subspace[k] = least * least;
    }
    c.clusters.push_back(cl);
  }
  return c;
}

}  // namespace

ModePairing pair_modes(const ModeSet& a, const ModeSet& b, const Eigen::MatrixXd& w, const PairingOptions& o) {
  const Flexible x = flexible(a, b, w, "first", "second");
  const Eigen::MatrixXd weighted_mac = mac(x.l, x.f, w);
  std::vector<int> band(static_cast<std::size_t>(std::max(x.nl, 0)));
  for (int i = 0; i < x.nl; ++i) band[static_cast<std::size_t>(i)] = i;
  const std::vector<int> partner = assign(x, weighted_mac, band, o.min_rigidity, o.frequency_weight);
  const Clustering cl = cluster(x, w, band, partner, o.cluster_gap);
  ModePairing m;
  m.partner.assign(band.size(), -1);
  m.mac.assign(band.size(), 0.0);
  for (std::size_t i = 0; i < band.size(); ++i) {
    const int j = partner[i];
    if (j < 0) continue;
    const double wmac = weighted_mac(static_cast<Eigen::Index>(i), j);
    const bool in_cluster = cl.cluster_of[i] >= 0;
    m.mac[i] = in_cluster ? std::max(wmac, cl.subspace[i]) : wmac;
    if (wmac >= o.mac_floor || (in_cluster && cl.subspace[i] >= o.mac_floor)) m.partner[i] = j;
  }
  return m;
}

Correlation correlate(const ModeSet& lumped, const ModeSet& fe, const Eigen::MatrixXd& w,
                      const CorrelationOptions& o) {
  const Flexible x = flexible(lumped, fe, w, "lumped", "FE");
  const Eigen::MatrixXd &l = x.l, &f = x.f;
  const Eigen::VectorXd &fl = x.fl, &ff = x.ff;
  const int nl = x.nl, nf = x.nf;
  Correlation c;
  c.lumped_rigid = lumped.n_rigid;
  c.fe_rigid = fe.n_rigid;
  c.rigid_counts_agree = lumped.n_rigid == fe.n_rigid;
  c.mac = mac(l, f);
  c.weighted_mac = mac(l, f, w);
  c.cross_orthogonality = cross_orthogonality(l, f, w);
  c.band_max_hz = o.band_max_hz > 0.0 ? o.band_max_hz : (nl > 0 ? fl.maxCoeff() : 0.0);
  c.band_min_hz = std::max(0.0, o.band_min_hz);
  c.reach_hz = nf > 0 ? ff.maxCoeff() / (1.0 + o.tolerance) : 0.0;

  std::vector<int> band;  // in the band and reached by the FE modes
  for (int i = 0; i < nl; ++i) {
    if (fl(i) > c.band_max_hz || fl(i) < c.band_min_hz) c.outside_band.push_back(i);
    else if (fl(i) > c.reach_hz) c.not_checked.push_back(i);
    else band.push_back(i);
  }
  const int p = static_cast<int>(band.size());
  const std::vector<int> partner = assign(x, c.weighted_mac, band, o.min_rigidity);
  Clustering grouped = cluster(x, w, band, partner, o.cluster_gap);
  c.clusters = std::move(grouped.clusters);
  const std::vector<int>& cluster_of = grouped.cluster_of;
  const std::vector<double>& subspace = grouped.subspace;

  std::vector<char> paired_fe(static_cast<std::size_t>(std::max(nf, 0)), 0);
  std::vector<int> passing;
  bool all = p > 0;
  for (int k = 0; k < p; ++k) {
    PairResult r;
    r.lumped = band[k];
    r.lumped_hz = fl(band[k]);
    r.cluster = cluster_of[k];
    r.subspace_mac = subspace[k];
    r.fe = partner[k];
    int best = -1;  // the FE mode of largest weighted MAC
    if (nf > 0) c.weighted_mac.row(r.lumped).maxCoeff(&best);
    if (r.fe >= 0) {
      r.fe_hz = ff(r.fe);
      r.delta = (r.lumped_hz - r.fe_hz) / r.fe_hz;
      r.mac = c.mac(r.lumped, r.fe);
      r.weighted_mac = c.weighted_mac(r.lumped, r.fe);
      r.cross_orthogonality = c.cross_orthogonality(r.lumped, r.fe);
    }
    const bool shape_ok = r.fe >= 0 && (r.weighted_mac >= o.mac_floor || (r.cluster >= 0 && r.subspace_mac >= o.mac_floor));
    const bool frequency_ok = r.fe >= 0 && std::abs(r.delta) <= o.tolerance;
    if (!shape_ok) {
      if (r.fe < 0 && best >= 0 && x.rf(best) < o.min_rigidity && c.weighted_mac(r.lumped, best) >= o.mac_floor) {
        r.reason = "the FE mode of largest weighted MAC (" + io::format("%.2f", c.weighted_mac(r.lumped, best)) + ", at " +
                   io::format("%.1f", ff(best)) + " Hz) is no partner: its gear bodies deform (least body rigidity " +
                   io::format("%.2g", x.rf(best)) + ", below " + io::format("%.2g", o.min_rigidity) + ")";
      } else if (r.fe < 0) {
        r.reason = "no FE mode left to pair with";
      } else {
        r.reason = "no FE mode with weighted MAC >= " + io::format("%.2f", o.mac_floor) + " (best " +
                   io::format("%.2f", c.weighted_mac(r.lumped, best)) + ", FE mode at " + io::format("%.1f", ff(best)) + " Hz)";
        r.fe = -1;  // not a partner
        r.fe_hz = r.delta = 0.0;
      }
    } else {
      paired_fe[static_cast<std::size_t>(r.fe)] = 1;
      if (!frequency_ok) r.reason = "frequency " + io::format("%+.2f %%", 100.0 * r.delta) + " outside +/-" + io::format("%.1f", 100.0 * o.tolerance) + " %";
    }
    r.nearest_fe = r.fe >= 0 ? r.fe : best;
    r.pass = shape_ok && frequency_ok;
    if (r.pass) passing.push_back(k);
    all = all && r.pass;
    c.pairs.push_back(r);
  }
  for (int j = 0; j < nf; ++j)
    if (!paired_fe[static_cast<std::size_t>(j)] && ff(j) <= c.band_max_hz && ff(j) >= c.band_min_hz) {
      c.unpaired_fe.push_back(j);
      int nearest = -1;
      if (c.weighted_mac.rows() > 0) c.weighted_mac.col(j).maxCoeff(&nearest);
      c.unpaired_nearest_lumped.push_back(nearest);
    }

  if (!passing.empty()) {
    Eigen::MatrixXd a(l.rows(), static_cast<Eigen::Index>(passing.size())), b(f.rows(), static_cast<Eigen::Index>(passing.size()));
    for (std::size_t k = 0; k < passing.size(); ++k) {
      a.col(static_cast<Eigen::Index>(k)) = l.col(c.pairs[static_cast<std::size_t>(passing[k])].lumped);
      b.col(static_cast<Eigen::Index>(k)) = f.col(c.pairs[static_cast<std::size_t>(passing[k])].fe);
    }
    // Inside a cluster of close modes only the subspace is defined: each FE block is turned onto
    // its lumped block (orthogonal Procrustes in the w inner product) before COMAC, so that a
    // rotation inside a repeated pair leaves it unchanged.
    for (int ci = 0; ci < static_cast<int>(c.clusters.size()); ++ci) {
      std::vector<Eigen::Index> cols;
      for (std::size_t k = 0; k < passing.size(); ++k)
        if (c.pairs[static_cast<std::size_t>(passing[k])].cluster == ci) cols.push_back(static_cast<Eigen::Index>(k));
      if (cols.size() < 2) continue;
      Eigen::MatrixXd ac(a.rows(), static_cast<Eigen::Index>(cols.size())), bc(b.rows(), static_cast<Eigen::Index>(cols.size()));
      for (std::size_t k = 0; k < cols.size(); ++k) ac.col(static_cast<Eigen::Index>(k)) = a.col(cols[k]), bc.col(static_cast<Eigen::Index>(k)) = b.col(cols[k]);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(bc.transpose() * w * ac, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::MatrixXd turned = bc * (svd.matrixU() * svd.matrixV().transpose());
      for (std::size_t k = 0; k < cols.size(); ++k) b.col(cols[k]) = turned.col(static_cast<Eigen::Index>(k));
    }
    c.comac = comac(a, b);
  } else {
    c.comac = Eigen::VectorXd::Zero(l.rows());
  }
  c.pass = c.rigid_counts_agree && all && c.not_checked.empty();
  const int n_pass = static_cast<int>(passing.size());
  const int n_band = p + static_cast<int>(c.not_checked.size());
  c.summary = std::to_string(n_pass) + " of " + std::to_string(n_band) + " lumped modes " +
              (c.band_min_hz > 0.0 ? "from " + io::format("%.0f", c.band_min_hz) + " " : std::string()) + "up to " +
              io::format("%.0f", c.band_max_hz) + " Hz paired (weighted MAC >= " + io::format("%.2f", o.mac_floor) +
              ", frequency within +/-" + io::format("%.1f", 100.0 * o.tolerance) + " %)";
  if (!c.not_checked.empty())
    c.summary += "; " + std::to_string(c.not_checked.size()) + " not checked (the FE modes reach " +
                 io::format("%.0f", c.reach_hz) + " Hz)";
  c.summary += "; " + std::to_string(c.unpaired_fe.size()) + " FE modes without a lumped partner";
  if (!c.outside_band.empty())
    c.summary += "; " + std::to_string(c.outside_band.size()) + " lumped modes " +
                 (c.band_min_hz > 0.0 ? "outside" : "above") + " the band";
  if (!c.rigid_counts_agree)
    c.summary += "; rigid-body modes differ: lumped " + std::to_string(c.lumped_rigid) + ", FE " + std::to_string(c.fe_rigid);
  return c;
}

}  // namespace gearvib::compare
