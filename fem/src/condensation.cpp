// Static condensation onto the lumped coordinates on the modal solve's factor (condensation.hpp).
#include "condensation.hpp"

#include <algorithm>
#include <cmath>

#include "body_fit.hpp"
#include "pencil.hpp"
#include "solved_coordinates.hpp"
#include "shifted_factor.hpp"

namespace gearvib::fem {

BorderedSolve::BorderedSolve(const ShiftedFactor& factor, int n, std::vector<int> border) : factor_(factor), border_(std::move(border)) {
  const auto k = static_cast<Eigen::Index>(border_.size());
  if (k == 0) return;
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n, k);
  for (Eigen::Index a = 0; a < k; ++a) e(border_[static_cast<std::size_t>(a)], a) = 1.0;
  x_ = factor.solve(e);
  Eigen::MatrixXd f(k, k);
  for (Eigen::Index a = 0; a < k; ++a) f.row(a) = x_.row(border_[static_cast<std::size_t>(a)]);
  f_.compute(f);
}

Eigen::MatrixXd BorderedSolve::solve(const Eigen::MatrixXd& b) const {
  const Eigen::MatrixXd z = factor_.solve(b);
  if (border_.empty()) return z;
  const auto k = static_cast<Eigen::Index>(border_.size());
  Eigen::MatrixXd z_b(k, b.cols());
  for (Eigen::Index a = 0; a < k; ++a) z_b.row(a) = z.row(border_[static_cast<std::size_t>(a)]);
  Eigen::MatrixXd y = z - x_ * f_.solve(z_b);
  zero_border(y);
  return y;
}

void BorderedSolve::zero_border(Eigen::MatrixXd& v) const {
  for (const int row : border_) v.row(row).setZero();
}

Refined refine(const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& apply,
               const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& precondition, const Eigen::MatrixXd& rhs,
               Eigen::MatrixXd& y, const Refinement& rule) {
  const Eigen::VectorXd column_scale = rhs.colwise().norm().transpose().cwiseMax(1e-300);
  const double scale = std::max(rhs.norm(), 1e-300);
  // the relative residual, and whether it meets the tolerance
  const auto measure = [&](const Eigen::MatrixXd& residual, bool& met) {
    if (rule.per_column) {
      const double worst = (residual.colwise().norm().transpose().array() / column_scale.array()).maxCoeff();
      met = worst <= rule.tolerance;
      return worst;
    }
    const double norm = residual.norm();
    met = norm <= rule.tolerance * scale;
    return norm / scale;
  };
  Refined out;
  double last = 1e300;
  bool met = false;
  for (; out.rounds < rule.max_rounds; ++out.rounds) {
    const Eigen::MatrixXd residual = rhs - apply(y);
    const double worst = measure(residual, met);
    if (met || (rule.until_stalled && worst > 0.5 * last)) {
      out.residual = std::min(last, worst);
      return out;
    }
    last = worst;
    y += precondition(residual);
  }
  out.residual = std::min(last, measure(rhs - apply(y), met));
  return out;
}

/// Static condensation onto the extra coordinates, K_ee − K_ei K_ii⁻¹ K_ie, minus the springs,
/// with the factor of A = K − σM that the modal solve has: A_ii⁻¹ by the bordered solve on the
/// extra coordinates, and K_ii Y = K_ie by refinement on it (contraction |σ| / (λ_ii + |σ|) per
/// round, λ_ii the interior's fixed-interface eigenvalues), so no mass is left in the result.
int condense(const Problem& problem, const SolvedCoordinates& dofs, const Pencil& pencil, const ShiftedFactor& factor, Solution& s) {
  const int n_extra = dofs.n_extra;
  std::vector<int> row(static_cast<std::size_t>(n_extra));
  for (int a = 0; a < n_extra; ++a) row[static_cast<std::size_t>(a)] = dofs.extra_row(a);
  for (int r : row)
    if (r < 0) return -1;  // a constrained extra coordinate: nothing to condense onto
  const BorderedSolve interior(factor, dofs.n, row);
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(dofs.n, n_extra);
  for (int a = 0; a < n_extra; ++a) e(row[static_cast<std::size_t>(a)], a) = 1.0;
  Eigen::MatrixXd k_ie = pencil.stiffness_times(e);  // the columns of K at the extra coordinates
  Eigen::MatrixXd k_ee(n_extra, n_extra);
  for (int a = 0; a < n_extra; ++a)
    for (int b = 0; b < n_extra; ++b) k_ee(a, b) = k_ie(row[static_cast<std::size_t>(a)], b);
  interior.zero_border(k_ie);  // their interior rows
  Eigen::MatrixXd y = interior.solve(k_ie);
  const auto k_ii = [&](const Eigen::MatrixXd& v) {
    Eigen::MatrixXd out = pencil.stiffness_times(v);
    interior.zero_border(out);
    return out;
  };
  const Refined refined = refine(k_ii, [&](const Eigen::MatrixXd& r) { return interior.solve(r); }, k_ie, y, Refinement{1e-12, 20, false, false});
  const Eigen::MatrixXd schur = k_ee - k_ie.transpose() * y;
  const Eigen::MatrixXd k = schur - problem.extra_stiffness;
  s.condensed_stiffness = 0.5 * (k + k.transpose());
  return refined.rounds;
}


namespace {

/// Per body the compliance of its disc between its hub node and its fitted motion (docs/compare.md,
/// "Attribution"): the hubs' compliance C with every lumped coordinate held (the springs in, the
/// meshes out) is (D + X)⁻¹, X the springs on the hubs and the solids' stiffness between the hubs
/// with the fitted motions free (condensed_stiffness, the teeth nodes condensed out), D what
/// holding the fitted motions adds: the discs. D⁻¹ = (I − C X)⁻¹ C; its diagonal blocks.
void hub_compliance(const Problem& problem, const SolvedCoordinates& dofs, const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& k_reg,
                    const std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)>& solve_reg_a, const Eigen::MatrixXd& y_g_h,
                    const Eigen::SparseMatrix<double, Eigen::RowMajor>& g, Solution& s) {
  const int n_ref = static_cast<int>(problem.references.size());
  const int n_fit = dofs.n_extra - 6 * static_cast<int>(problem.teeth_nodes.size());
  if (s.condensed_stiffness.rows() != dofs.n_extra) return;
  std::vector<int> hub;  // the hubs' extra coordinates
  for (const ReferenceNode& r : problem.references)
    for (int c = 0; c < 6; ++c) hub.push_back(r.offset + c);
  const int n_h = 6 * n_ref;
  // Without the meshes and with the engine and load held, the train falls apart into its
  // pieces (the input pinion, each counter-shaft with its two bodies, the output gear), which
  // no load couples: one load case per hub of a piece serves every piece at once. Body b is hub
  // `slot` 0 or 1 of piece `piece` (the bodies in the lumped model's order).
  const auto piece = [](int b) { return b == 0 ? 0 : (b + 1) / 2; };
  const auto slot = [](int b) { return b > 0 && b % 2 == 0 ? 1 : 0; };
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(dofs.n, 12);
  for (int b = 0; b < n_ref; ++b)
    for (int k = 0; k < 6; ++k) rhs(dofs.extra_row(hub[static_cast<std::size_t>(6 * b + k)]), 6 * slot(b) + k) = 1.0;
  // To 1e-6 per column: the attribution needs a few digits of the discs' compliance.
  Eigen::MatrixXd y = solve_reg_a(rhs);
  refine(k_reg, solve_reg_a, rhs, y, Refinement{1e-6, 30, true, true});
  const Eigen::MatrixXd p = y - y_g_h * (g * y);  // the fitted motions held
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n_h, n_h);
  for (int a = 0; a < n_ref; ++a)
    for (int b = 0; b < n_ref; ++b)
      if (piece(a) == piece(b))
        for (int k = 0; k < 6; ++k)
          c.block(6 * a + k, 6 * b, 1, 6) = p.block(dofs.extra_row(hub[static_cast<std::size_t>(6 * a + k)]), 6 * slot(b), 1, 6);
  c = (0.5 * (c + c.transpose())).eval();
  // X: the springs without the meshes, and the solids between the hubs with the teeth nodes free.
  Eigen::MatrixXd springs = problem.extra_stiffness;
  for (std::size_t i = 0; i < problem.gear_mesh_vectors.size(); ++i)
    springs -= problem.gear_mesh_stiffness[i] * problem.gear_mesh_vectors[i] * problem.gear_mesh_vectors[i].transpose();
  const Eigen::MatrixXd& k = s.condensed_stiffness;
  Eigen::MatrixXd solids = k.topLeftCorner(n_fit, n_fit);
  if (const int n_t = dofs.n_extra - n_fit; n_t > 0)
    solids -= k.topRightCorner(n_fit, n_t) * Eigen::LDLT<Eigen::MatrixXd>(k.bottomRightCorner(n_t, n_t)).solve(k.bottomLeftCorner(n_t, n_fit));
  Eigen::MatrixXd x(n_h, n_h);
  for (int a = 0; a < n_h; ++a)
    for (int b = 0; b < n_h; ++b) {
      const int ra = hub[static_cast<std::size_t>(a)], rb = hub[static_cast<std::size_t>(b)];
      x(a, b) = springs(ra, rb) + solids(ra, rb);
    }
  const Eigen::MatrixXd d_inv = (Eigen::MatrixXd::Identity(n_h, n_h) - c * x).partialPivLu().solve(c);
  s.hub_compliance.assign(static_cast<std::size_t>(n_ref), Eigen::Matrix<double, 6, 6>::Zero());
  for (int b = 0; b < n_ref; ++b) {
    const Eigen::Matrix<double, 6, 6> block = d_inv.block<6, 6>(6 * b, 6 * b);
    s.hub_compliance[static_cast<std::size_t>(b)] = 0.5 * (block + block.transpose());
  }
}

}  // namespace

/// The FE stiffness on the lumped coordinates q (each body's fitted rigid motion, q = G z, which
/// adds no stiffness) and the engine and load coordinates r, without the mesh springs: minimise
/// ½zᵀKz over the solved coordinates z with Gz = q and z_r = r. The interior (everything but r)
/// alone is singular (a counter-shaft turns freely without its meshes), so it is regularised by
/// GᵀWG, which costs the constant ½qᵀWq on the constraint set and is taken off at the end:
/// K_reg = K_uu + GᵀWG, Y = K_reg⁻¹[K_ur, Gᵀ, B, E_m] (by refinement on the factor of K − σM, the
/// regularisation by Woodbury), H = G Y_G, D = G Y_r and
///   K(r, q) = [[S_r + DᵀH⁻¹D, DᵀH⁻¹], [H⁻¹D, H⁻¹ − W]],  S_r = K_rr − K_ruY_r.
/// Each mesh b_i then acts in series: internal compliance P = K_reg⁻¹ − Y_G H⁻¹ Y_Gᵀ, transfer
/// X = [−Y_r + Y_G H⁻¹D, Y_G H⁻¹] from (r, q) to the interior.
CalibrationCost calibrate(const Problem& problem, const SolvedCoordinates& dofs, const DofMap* whole, const Pencil& pencil,
                          const ShiftedFactor& factor, Solution& s) {
  const int n = dofs.n;
  const int n_ref = static_cast<int>(problem.references.size());
  const int n_mesh = static_cast<int>(problem.gear_mesh_vectors.size());
  if (n_ref == 0 || n_mesh == 0) return {};
  for (int a = 0; a < dofs.n_extra; ++a)
    if (dofs.extra_row(a) < 0) return {};  // a constrained extra coordinate: no calibration
  // Retained r: the extra coordinates of no node (engine, load).
  std::vector<bool> on_node(static_cast<std::size_t>(dofs.n_extra), false);
  for (const auto* nodes : {&problem.references, &problem.teeth_nodes})
    for (const ReferenceNode& node : *nodes)
      for (int c = 0; c < 6; ++c) on_node[static_cast<std::size_t>(node.offset + c)] = true;
  std::vector<int> r_extra, r_row;
  for (int a = 0; a < dofs.n_extra; ++a)
    if (!on_node[static_cast<std::size_t>(a)]) r_extra.push_back(a), r_row.push_back(dofs.extra_row(a));
  const int n_r = static_cast<int>(r_row.size());
  // Interior solves with A = K − σM bordered on r.
  const BorderedSolve interior(factor, n, r_row);
  const auto zero_r = [&](Eigen::MatrixXd& v) { interior.zero_border(v); };
  const auto solve_a = [&](const Eigen::MatrixXd& rhs) { return interior.solve(rhs); };
  Eigen::MatrixXd e_r = Eigen::MatrixXd::Zero(n, n_r);
  for (int k = 0; k < n_r; ++k) e_r(r_row[static_cast<std::size_t>(k)], k) = 1.0;
  // The fit operator, the regularisation W = ω² A_b per body and its Woodbury pieces.
  Eigen::SparseMatrix<double, Eigen::RowMajor> g;
  std::vector<Eigen::Matrix<double, 6, 6>> gram;
  fit_operator(problem, whole, g, gram);
  const double omega2 = 25.0 * std::abs(s.shift);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(6 * n_ref, 6 * n_ref);
  for (int b = 0; b < n_ref; ++b) w.block<6, 6>(6 * b, 6 * b) = omega2 * gram[static_cast<std::size_t>(b)];
  const Eigen::MatrixXd gt = Eigen::MatrixXd(g.transpose());
  // K without the meshes, applied: K y − Σ k b (bᵀy).
  std::vector<Eigen::VectorXd> b_solved;
  for (int i = 0; i < n_mesh; ++i) {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < dofs.n_extra; ++a) b(dofs.extra_row(a)) = problem.gear_mesh_vectors[static_cast<std::size_t>(i)](a);
    b_solved.push_back(b);
  }
  const auto k_nm = [&](const Eigen::MatrixXd& y) {
    Eigen::MatrixXd out = pencil.stiffness_times(y);
    for (int i = 0; i < n_mesh; ++i) out -= problem.gear_mesh_stiffness[static_cast<std::size_t>(i)] * b_solved[static_cast<std::size_t>(i)] * (b_solved[static_cast<std::size_t>(i)].transpose() * y);
    return out;
  };
  // (A_uu − Σ k b bᵀ + GᵀWG)⁻¹ by Woodbury with U = [B, Gᵀ], C = diag(−k, W): the preconditioner
  // of the refinement differs from K_reg by −σM only.
  Eigen::MatrixXd u(n, n_mesh + 6 * n_ref);
  for (int i = 0; i < n_mesh; ++i) u.col(i) = b_solved[static_cast<std::size_t>(i)];
  u.rightCols(6 * n_ref) = gt;
  zero_r(u);
  const Eigen::MatrixXd z_u = solve_a(u);
  Eigen::MatrixXd c_inv = Eigen::MatrixXd::Zero(n_mesh + 6 * n_ref, n_mesh + 6 * n_ref);
  for (int i = 0; i < n_mesh; ++i) c_inv(i, i) = -1.0 / problem.gear_mesh_stiffness[static_cast<std::size_t>(i)];
  c_inv.bottomRightCorner(6 * n_ref, 6 * n_ref) = w.inverse();
  const Eigen::PartialPivLU<Eigen::MatrixXd> s_u(Eigen::MatrixXd(c_inv + u.transpose() * z_u));
  const auto solve_reg_a = [&](const Eigen::MatrixXd& rhs) {
    const Eigen::MatrixXd y = solve_a(rhs);
    return Eigen::MatrixXd(y - z_u * s_u.solve(u.transpose() * y));
  };
  const auto k_reg = [&](const Eigen::MatrixXd& y) {
    Eigen::MatrixXd out = k_nm(y);
    zero_r(out);
    out += gt * (w * (g * y));
    return out;
  };
  // The node each gear mesh side acts on: its teeth node, or its only node.
  std::vector<int> teeth_node(static_cast<std::size_t>(n_ref));
  for (int b = 0; b < n_ref; ++b)
    teeth_node[static_cast<std::size_t>(b)] = problem.teeth_nodes.empty() ? problem.references[static_cast<std::size_t>(b)].offset
                                                                          : problem.teeth_nodes[static_cast<std::size_t>(b)].offset;
  // Right-hand sides [K_ur, Gᵀ, E_m] (the meshes' b_i live on the E_m coordinates).
  const int n_rhs = n_r + 6 * n_ref + 6 * n_ref;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, n_rhs);
  {
    Eigen::MatrixXd k_ur = k_nm(e_r);
    zero_r(k_ur);
    rhs.leftCols(n_r) = k_ur;
    rhs.middleCols(n_r, 6 * n_ref) = gt;
    for (int b = 0; b < n_ref; ++b)
      for (int c = 0; c < 6; ++c) rhs(dofs.extra_row(teeth_node[static_cast<std::size_t>(b)] + c), n_r + 6 * n_ref + 6 * b + c) = 1.0;
    zero_r(rhs);
  }
  // Refinement until the largest column residual (relative to its column) is below 1e-9 or
  // falls no more (the round-off floor of the regularised operator is near 1e-9).
  Eigen::MatrixXd y = solve_reg_a(rhs);
  const Refined refined = refine(k_reg, solve_reg_a, rhs, y, Refinement{1e-9, 30, true, true});
  s.calibration_residual = refined.residual;
  const auto y_r = y.leftCols(n_r), y_g = y.middleCols(n_r, 6 * n_ref), y_e = y.rightCols(6 * n_ref);
  const Eigen::MatrixXd h = g * y_g;
  const Eigen::LDLT<Eigen::MatrixXd> h_factor(0.5 * (h + h.transpose()));
  const Eigen::MatrixXd h_inv = h_factor.solve(Eigen::MatrixXd::Identity(6 * n_ref, 6 * n_ref));
  const Eigen::MatrixXd d = g * y_r;
  Eigen::MatrixXd k_rr(n_r, n_r);
  {
    const Eigen::MatrixXd k_col = k_nm(e_r);
    for (int a = 0; a < n_r; ++a) k_rr.row(a) = k_col.row(r_row[static_cast<std::size_t>(a)]);
  }
  const Eigen::MatrixXd s_r = k_rr - rhs.leftCols(n_r).transpose() * y_r;
  // The blocks on (r, q), placed on the fitted coordinates (q_b at body b's offset).
  std::vector<int> place;
  for (int a : r_extra) place.push_back(a);
  for (int b = 0; b < n_ref; ++b)
    for (int c = 0; c < 6; ++c) place.push_back(problem.references[static_cast<std::size_t>(b)].offset + c);
  const int n_p = static_cast<int>(place.size());
  Eigen::MatrixXd k(n_p, n_p);
  k.topLeftCorner(n_r, n_r) = s_r + d.transpose() * h_inv * d;
  k.topRightCorner(n_r, 6 * n_ref) = d.transpose() * h_inv;
  k.bottomLeftCorner(6 * n_ref, n_r) = h_inv * d;
  k.bottomRightCorner(6 * n_ref, 6 * n_ref) = h_inv - w;
  const int n_fit = dofs.n_extra - 6 * static_cast<int>(problem.teeth_nodes.size());
  s.calibrated_structure = Eigen::MatrixXd::Zero(n_fit, n_fit);
  for (int a = 0; a < n_p; ++a)
    for (int c = 0; c < n_p; ++c) s.calibrated_structure(place[static_cast<std::size_t>(a)], place[static_cast<std::size_t>(c)]) = 0.5 * (k(a, c) + k(c, a));
  // Per body: transfer and compliance at the node its mesh acts on.
  const Eigen::MatrixXd y_g_h = y_g * h_inv;  // X's q columns
  const Eigen::MatrixXd p_e = y_e - y_g_h * (g * y_e);
  s.teeth_transfer.assign(static_cast<std::size_t>(n_ref), Eigen::Matrix<double, 6, 6>::Zero());
  s.teeth_compliance.assign(static_cast<std::size_t>(n_ref), Eigen::Matrix<double, 6, 6>::Zero());
  for (int b = 0; b < n_ref; ++b)
    for (int c = 0; c < 6; ++c) {
      const int row = dofs.extra_row(teeth_node[static_cast<std::size_t>(b)] + c);
      s.teeth_transfer[static_cast<std::size_t>(b)].row(c) = y_g_h.block(row, 6 * b, 1, 6);
      s.teeth_compliance[static_cast<std::size_t>(b)].row(c) = p_e.block(row, 6 * b, 1, 6);
    }
  for (auto& c : s.teeth_compliance) c = (0.5 * (c + c.transpose())).eval();
  hub_compliance(problem, dofs, k_reg, solve_reg_a, y_g_h, g, s);
  // How far the per-mesh form is from exact: cross compliance between meshes, leaking vectors.
  // b_i = E_m β_i (β_i: w_i on the mesh-node coordinates), so P b_i = p_e β_i.
  Eigen::MatrixXd beta = Eigen::MatrixXd::Zero(6 * n_ref, n_mesh), b_all(n, n_mesh);
  for (int i = 0; i < n_mesh; ++i) {
    b_all.col(i) = b_solved[static_cast<std::size_t>(i)];
    for (int b = 0; b < n_ref; ++b)
      for (int c = 0; c < 6; ++c) beta(6 * b + c, i) = b_all(dofs.extra_row(teeth_node[static_cast<std::size_t>(b)] + c), i);
  }
  const Eigen::MatrixXd cc = b_all.transpose() * (p_e * beta);
  const Eigen::MatrixXd v_q = h_inv * (y_g.transpose() * b_all);  // the q part of Xᵀb
  s.gear_mesh_cross_compliance = s.gear_mesh_vector_leak = 0.0;
  for (int i = 0; i < n_mesh; ++i) {
    for (int j = 0; j < n_mesh; ++j)
      if (i != j) s.gear_mesh_cross_compliance = std::max(s.gear_mesh_cross_compliance, std::abs(cc(i, j)) / std::sqrt(std::abs(cc(i, i) * cc(j, j))));
    double own = 0.0, all = v_q.col(i).squaredNorm();
    for (const int b : problem.gear_mesh_bodies[static_cast<std::size_t>(i)]) own += v_q.col(i).segment<6>(6 * b).squaredNorm();
    if (all > 0.0) s.gear_mesh_vector_leak = std::max(s.gear_mesh_vector_leak, std::sqrt(std::max(all - own, 0.0) / all));
  }
  return {n_rhs, refined.rounds};
}

}  // namespace gearvib::fem
