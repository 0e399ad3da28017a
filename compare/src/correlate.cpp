#include "gearvib/compare/correlate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gearvib/compare/assignment.hpp"
#include "gearvib/compare/mac.hpp"
#include "gearvib/compare/subspace.hpp"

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

std::string percent(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%+.2f %%", 100.0 * x);
  return buffer;
}
std::string fixed(double x, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

}  // namespace

Correlation correlate(const ModeSet& lumped, const ModeSet& fe, const Eigen::MatrixXd& w,
                      const CorrelationOptions& o) {
  if (lumped.shapes.rows() != fe.shapes.rows() || w.rows() != lumped.shapes.rows() || w.cols() != w.rows())
    throw std::invalid_argument("correlate: the mode sets and the weight need the same coordinates");
  Correlation c;
  c.lumped_rigid = lumped.n_rigid;
  c.fe_rigid = fe.n_rigid;
  c.rigid_counts_agree = lumped.n_rigid == fe.n_rigid;
  const int nl = static_cast<int>(lumped.shapes.cols()) - lumped.n_rigid;
  const int nf = static_cast<int>(fe.shapes.cols()) - fe.n_rigid;
  const Eigen::MatrixXd l = w_normalised(lumped.shapes.rightCols(std::max(nl, 0)), w);
  const Eigen::MatrixXd f = w_normalised(fe.shapes.rightCols(std::max(nf, 0)), w);
  const Eigen::VectorXd fl = lumped.frequencies_hz.tail(std::max(nl, 0));
  const Eigen::VectorXd ff = fe.frequencies_hz.tail(std::max(nf, 0));
  c.mac = mac(l, f);
  c.weighted_mac = mac(l, f, w);
  c.cross_orthogonality = cross_orthogonality(l, f, w);
  c.band_max_hz = o.band_max_hz > 0.0 ? o.band_max_hz : (nf > 0 ? ff.maxCoeff() / (1.0 + o.tolerance) : 0.0);

  std::vector<int> band;
  for (int i = 0; i < nl; ++i)
    if (fl(i) <= c.band_max_hz) band.push_back(i);
  const int p = static_cast<int>(band.size());
  std::vector<int> partner(static_cast<std::size_t>(p), -1);
  if (p > 0 && nf > 0) {
    // Rows: lumped modes in the band; columns: FE modes, padded with never-good dummies.
    const int cols = std::max(nf, p);
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(p, cols, 2.0);
    for (int i = 0; i < p; ++i)
      for (int j = 0; j < nf; ++j) {
        // 1 − MAC, with a small frequency term that only breaks ties (degenerate pairs).
        const double df = std::abs(fl(band[i]) - ff(j)) / std::max(ff(j), 1e-300);
        cost(i, j) = 1.0 - c.weighted_mac(band[i], j) + 1e-3 * std::min(df, 1.0);
      }
    const std::vector<int> assignment = min_cost_assignment(cost);
    for (int i = 0; i < p; ++i) partner[i] = assignment[i] < nf ? assignment[i] : -1;
  }

  // Clusters of close lumped modes, compared with their partners as subspaces.
  Eigen::VectorXd band_hz(p);
  for (int i = 0; i < p; ++i) band_hz(i) = fl(band[i]);
  std::vector<int> cluster_of(static_cast<std::size_t>(p), -1);
  std::vector<double> subspace(static_cast<std::size_t>(p), 0.0);
  for (const auto& group : clusters(band_hz, o.cluster_gap)) {
    if (group.size() < 2) continue;
    Cluster cl;
    for (int k : group) {
      cl.lumped.push_back(band[k]);
      if (partner[k] >= 0) cl.fe.push_back(partner[k]);
    }
    if (cl.fe.size() == cl.lumped.size()) {
      Eigen::MatrixXd a(l.rows(), static_cast<Eigen::Index>(cl.lumped.size())), b(f.rows(), static_cast<Eigen::Index>(cl.fe.size()));
      for (std::size_t k = 0; k < cl.lumped.size(); ++k) a.col(static_cast<Eigen::Index>(k)) = l.col(cl.lumped[k]);
      for (std::size_t k = 0; k < cl.fe.size(); ++k) b.col(static_cast<Eigen::Index>(k)) = f.col(cl.fe[k]);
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
      cluster_of[k] = static_cast<int>(c.clusters.size());
      subspace[k] = least * least;
    }
    c.clusters.push_back(cl);
  }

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
      if (r.fe < 0) {
        r.reason = "no FE mode left to pair with";
      } else {
        int best = 0;
        c.weighted_mac.row(r.lumped).maxCoeff(&best);
        r.reason = "no FE mode with weighted MAC >= " + fixed(o.mac_floor, 2) + " (best " +
                   fixed(c.weighted_mac(r.lumped, best), 2) + ", FE mode at " + fixed(ff(best), 1) + " Hz)";
        r.fe = -1;  // not a partner
        r.fe_hz = r.delta = 0.0;
      }
    } else {
      paired_fe[static_cast<std::size_t>(r.fe)] = 1;
      if (!frequency_ok) r.reason = "frequency " + percent(r.delta) + " outside +/-" + fixed(100.0 * o.tolerance, 1) + " %";
    }
    r.pass = shape_ok && frequency_ok;
    if (r.pass) passing.push_back(k);
    all = all && r.pass;
    c.pairs.push_back(r);
  }
  for (int j = 0; j < nf; ++j)
    if (!paired_fe[static_cast<std::size_t>(j)] && ff(j) <= c.band_max_hz) c.unpaired_fe.push_back(j);

  if (!passing.empty()) {
    Eigen::MatrixXd a(l.rows(), static_cast<Eigen::Index>(passing.size())), b(f.rows(), static_cast<Eigen::Index>(passing.size()));
    for (std::size_t k = 0; k < passing.size(); ++k) {
      a.col(static_cast<Eigen::Index>(k)) = l.col(c.pairs[static_cast<std::size_t>(passing[k])].lumped);
      b.col(static_cast<Eigen::Index>(k)) = f.col(c.pairs[static_cast<std::size_t>(passing[k])].fe);
    }
    c.comac = comac(a, b);
  } else {
    c.comac = Eigen::VectorXd::Zero(l.rows());
  }
  c.pass = c.rigid_counts_agree && all;
  const int n_pass = static_cast<int>(passing.size());
  c.summary = std::to_string(n_pass) + " of " + std::to_string(p) + " lumped modes up to " +
              fixed(c.band_max_hz, 0) + " Hz paired (weighted MAC >= " + fixed(o.mac_floor, 2) +
              ", frequency within +/-" + fixed(100.0 * o.tolerance, 1) + " %); " +
              std::to_string(c.unpaired_fe.size()) + " FE modes without a lumped partner";
  if (!c.rigid_counts_agree)
    c.summary += "; rigid-body modes differ: lumped " + std::to_string(c.lumped_rigid) + ", FE " + std::to_string(c.fe_rigid);
  return c;
}

}  // namespace gearvib::compare
