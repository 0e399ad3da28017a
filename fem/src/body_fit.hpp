#pragma once
// The rigid-body motion of each gear body fitted to a displacement field (private header):
// mass-weighted least squares about the body's centre, u ≈ G(x − c) [a; θ] with G = [I, −[d]×].
// One integrator over the bodies' cells serves both the fit operator on the solved coordinates
// (the calibration's constraint, condensation.cpp) and the fitted motions of the modes with
// their energy shares (the solve's last stage).
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <deal.II/fe/fe_values.h>

#include "dof_map.hpp"

namespace gearvib::fem {
class Pencil;
}

namespace gearvib::fem {

/// Rigid motion at offset d from a centre: u = a + θ × d = G(d) [a; θ] with G = [I, −[d]×].
inline Eigen::Matrix<double, 3, 6> rigid_motion(const Eigen::Vector3d& d) {
  Eigen::Matrix<double, 3, 6> g;
  g << 1, 0, 0, 0, d.z(), -d.y(),
       0, 1, 0, -d.z(), 0, d.x(),
       0, 0, 1, d.y(), -d.x(), 0;
  return g;
}

/// What the fit knows of the bodies, on every rank of an MPI run: the body of each group (the
/// index of its reference node, −1 none), each group's density, each body's centre.
struct FitBodies {
  std::vector<int> body_of_group;
  std::vector<double> density;  ///< kg/m³, per group
  std::vector<double> centres;  ///< 3 per body
  std::size_t bodies() const { return centres.size() / 3; }
  std::size_t groups() const { return body_of_group.size(); }
};
FitBodies fit_bodies(const Problem& problem);

/// Cells with their body, and the quadrature of the fit over them: every cell of a problem's
/// mesh, or a batch of them on one rank of an MPI run (row_assembly.hpp).
class BodyQuadrature {
 public:
  using Cell = dealii::DoFHandler<3>::active_cell_iterator;
  /// Every cell of the mesh of `dofs`.
  BodyQuadrature(const Problem& problem, const DofMap& dofs);
  /// `cells` of `fields`.
  BodyQuadrature(FitBodies bodies, const Discretisation& fields, std::vector<Cell> cells);
  const std::vector<Cell>& cells() const { return cells_; }
  std::size_t bodies() const { return bodies_.bodies(); }
  std::size_t groups() const { return bodies_.groups(); }
  /// The displacement component of each cell-local coordinate.
  const std::vector<unsigned>& local_component() const { return local_component_; }
  unsigned dofs_per_cell() const { return fields_.fe.n_dofs_per_cell(); }
  /// FEValues for integrate(), one per thread.
  std::unique_ptr<dealii::FEValues<3>> make_values() const;
  /// For each cell c in [begin, end) of cells() (bodies' cells only unless `every_cell`), after
  /// `values` is set on it: on_cell(c, group, body); on_point(q, w, g) at each quadrature point
  /// with w = ρ JxW and g = G(x − c_body) (null on a cell of no body); then on_done(body).
  template <typename OnCell, typename OnPoint, typename OnDone>
  void integrate(std::size_t begin, std::size_t end, bool every_cell, dealii::FEValues<3>& values, OnCell&& on_cell, OnPoint&& on_point,
                 OnDone&& on_done) const {
    const unsigned points = values.get_quadrature().size();
    for (std::size_t c = begin; c < end; ++c) {
      const Cell& cell = cells_[c];
      const int group = static_cast<int>(cell->material_id());
      const int body = bodies_.body_of_group[static_cast<std::size_t>(group)];
      if (body < 0 && !every_cell) continue;
      const double rho = bodies_.density[static_cast<std::size_t>(group)];
      values.reinit(cell);
      on_cell(c, group, body);
      const double* centre = body < 0 ? nullptr : bodies_.centres.data() + 3 * body;
      for (unsigned q = 0; q < points; ++q) {
        const double w = rho * values.JxW(q);
        if (!centre) {
          on_point(q, w, static_cast<const Eigen::Matrix<double, 3, 6>*>(nullptr));
          continue;
        }
        const dealii::Point<3>& x = values.quadrature_point(q);
        const Eigen::Matrix<double, 3, 6> g = rigid_motion(Eigen::Vector3d(x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]));
        on_point(q, w, &g);
      }
      on_done(body);
    }
  }

 private:
  FitBodies bodies_;
  const Discretisation& fields_;
  std::vector<Cell> cells_;
  std::vector<unsigned> local_component_;
};

/// The fit operator on the solved coordinates: per body b the rows 6b … 6b+5 of
/// F = A_b⁻¹ ∫ρ Gᵀ N dV (tied coordinates through their constraint lines), and A_b = ∫ρ GᵀG dV.
/// On one process over the cells of `whole`; under mpirun (`whole` null) on rank 0 from the
/// ranks' parts (rank_dofs.hpp): each rank integrates the cells it counts, each coordinate's
/// integral is summed on its owner, which gives its entries of F.
void fit_operator(const Problem& problem, const DofMap* whole, Eigen::SparseMatrix<double, Eigen::RowMajor>& g,
                  std::vector<Eigen::Matrix<double, 6, 6>>& gram);
/// On a worker rank: its part of rank 0's fit_operator().
void fit_operator_on_this_rank();
/// The fit operator over the cells of `quadrature` (fit_operator()).
void fit_operator(const BodyQuadrature& quadrature, const DofMap& dofs, Eigen::SparseMatrix<double, Eigen::RowMajor>& g,
                  std::vector<Eigen::Matrix<double, 6, 6>>& gram);

/// For the modes `phi` (solved coordinates × modes, signed as reported): each body's fitted rigid
/// motion (into s.fitted, at its reference offset), the share of its kinetic energy that motion
/// carries (s.body_rigidity), and each group's share of the mode's kinetic energy (s.group_energy;
/// `extra_values` the extra coordinates × modes, whose inertias `problem.extra_mass` count in the
/// total). On one process over the cells of `whole`; under mpirun (`whole` null, the modes kept
/// on the ranks, rank_modes.hpp) every rank integrates the cells it counts (RankDofs::batch()),
/// with the values of the coordinates they touch from the ranks that keep them, and the sums are
/// reduced onto rank 0; `phi` then only gives the number of modes. Under mpirun with `piece`:
/// every rank also keeps its cells of the fit, connected, with the mode fields on them (this
/// rank's into *piece, the others' in kept_piece()): the mesh in one piece per rank, each cell in
/// one, for write_vtu()'s .pvtu.
void fit_rigid_motions(const Problem& problem, const DofMap* whole, const Eigen::MatrixXd& phi, const Eigen::MatrixXd& extra_values,
                       Solution& s, std::unique_ptr<Discretisation>* piece = nullptr);
/// On a worker rank: its part of rank 0's fit_rigid_motions() of `count` modes (`piece`: it keeps
/// its piece of the mode fields, else none).
void fit_on_this_rank(int count, bool piece);

/// Under mpirun, on rank 0: the mode fields of the `count` modes kept on the ranks on the whole
/// mesh, joined from every rank's counted cells in the mesh's order (cells that share a vertex
/// share it), for the outputs that draw the whole mesh. The ranks keep their modes.
std::unique_ptr<Discretisation> gather_fields(int count);
/// On a worker rank: its part of gather_fields().
void gather_fields_on_this_rank();

}  // namespace gearvib::fem
