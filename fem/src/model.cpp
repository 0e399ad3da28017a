// Assembly and modal solve of the FE model (deal.II + CHOLMOD + Spectra).
#include "gearvib/fem/model.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <future>
#include <map>
#include <numeric>
#include <sstream>

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <deal.II/base/parallel.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "block_lanczos.hpp"
#include "mode_fields.hpp"
#include "residual_sums.hpp"
#include "row_assembly.hpp"
#include "slepc_eigensolver.hpp"
#include "gearvib/fem/mpi.hpp"

namespace gearvib::fem {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}


namespace {

using dealii::types::global_dof_index;
using SpMat = Eigen::SparseMatrix<double>;


/// Times the stages of a solve and reports each to the progress callback.
class Stages {
 public:
  Stages(Solution& s, const std::function<void(const std::string&)>& progress) : s_(s), progress_(progress) {}
  void start() { t0_ = std::chrono::steady_clock::now(); }
  void done(const std::string& stage, const std::string& detail) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    s_.costs.push_back({stage, seconds, peak_rss_mb()});
    if (progress_) {
      std::ostringstream line;
      line.precision(3);
      line << stage << ": " << detail << " (" << seconds << " s, peak " << static_cast<long>(peak_rss_mb()) << " MB)";
      progress_(line.str());
    }
    start();
  }
  void say(const std::string& text) const {
    if (progress_) progress_(text);
  }

 private:
  Solution& s_;
  const std::function<void(const std::string&)>& progress_;
  std::chrono::steady_clock::time_point t0_;
};

/// CHOLMOD's supernodal Cholesky factor, with the count of the values it stores.
class CholmodFactor : public Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> {
 public:
  /// Values stored in the supernodes of L (cholmod_factor::xsize: its dense blocks, zeros of
  /// the supernodal amalgamation included, as MUMPS's INFOG(29) counts its fronts).
  double stored_entries() const { return m_cholmodFactor ? static_cast<double>(m_cholmodFactor->xsize) : 0.0; }
};

/// y = (K − σM)⁻¹ x with the factor computed once outside (Spectra's shift-invert op), CHOLMOD's
/// or MUMPS's (SlepcShiftInvert).
template <typename Factor>
class ShiftInvert {
 public:
  using Scalar = double;
  ShiftInvert(const Factor& factor, Eigen::Index n, const Stages& stages) : factor_(factor), n_(n), stages_(stages) {}
  Eigen::Index rows() const { return n_; }
  Eigen::Index cols() const { return n_; }
  void set_shift(const Scalar&) {}
  /// Deflates the M-orthonormal columns of `r` (with m_r = M r): y = (I − r m_rᵀ)(K − σM)⁻¹ x.
  void deflate(const Eigen::MatrixXd* r, const Eigen::MatrixXd* m_r) { r_ = r, m_r_ = m_r; }
  void perform_op(const Scalar* x, Scalar* y) const {
    Eigen::Map<const Eigen::VectorXd> in(x, n_);
    Eigen::Map<Eigen::VectorXd> out(y, n_);
    out = factor_.solve(in);
    if (r_) out.noalias() -= *r_ * (m_r_->transpose() * out);
    if (++count_ % 50 == 0) stages_.say("lanczos: " + std::to_string(count_) + " solves");
  }
  int count() const { return count_; }

 private:
  const Factor& factor_;
  Eigen::Index n_;
  const Stages& stages_;
  const Eigen::MatrixXd* r_ = nullptr;
  const Eigen::MatrixXd* m_r_ = nullptr;
  mutable int count_ = 0;
};

/// Up to this many solved coordinates, a dense solve gives every mode (its O(n³) cost: 0.61 s at
/// 884 coordinates on the benchmark machine, where Lanczos took 0.05 s).
constexpr int kDenseLimit = 300;
/// A request for half the modes or more is solved densely up to this many coordinates: Lanczos
/// with a Krylov space the size of the problem loses orthogonality (measured: 3 digits left on
/// 392 coordinates with every mode asked), where the dense solve keeps them all.
constexpr int kDenseAllModesLimit = 4000;
/// Spectra's convergence test: residual of each Ritz pair below this times its Ritz value.
constexpr double kLanczosTolerance = 1e-10;
/// Relative gap below which the next mode continues a cluster that the mode count would split.
constexpr double kClusterGap = 1e-3;

using dealii::Point;

}  // namespace

std::string digits_warning(const Solution& s, int used, double floor) {
  const int n = used < 0 ? static_cast<int>(s.digits.size()) : std::min(used, static_cast<int>(s.digits.size()));
  int mode = -1;
  for (int j = s.n_rigid; j < n; ++j)
    if (mode < 0 || s.digits(j) < s.digits(mode)) mode = j;
  if (mode < 0 || !(s.digits(mode) < floor)) return "";
  return "frequency digits: mode " + std::to_string(mode + 1) + " (" + io::format("%.6g", s.frequencies_hz(mode)) +
         " Hz) keeps only " + io::format("%.1f", s.digits(mode)) + " significant digits (|d lambda| <= " +
         io::format("%.2e", s.eigenvalue_bounds(mode)) + " rad^2/s^2), fewer than " + io::format("%.1f", floor);
}

namespace {

/// Rigid motion at offset d from a centre: u = a + θ × d = G(d) [a; θ] with G = [I, −[d]×].
Eigen::Matrix<double, 3, 6> rigid_motion(const Eigen::Vector3d& d) {
  Eigen::Matrix<double, 3, 6> g;
  g << 1, 0, 0, 0, d.z(), -d.y(),
       0, 1, 0, -d.z(), 0, d.x(),
       0, 0, 1, d.y(), -d.x(), 0;
  return g;
}

/// The modal solve in stages on one private state (deal.II step-8's shape): grid and DoFs,
/// reference-node ties (the input checks, before any assembly), assembly, the eigen-solve
/// (dense, or factorization + Lanczos with rigid-body deflation), mode selection, accuracy,
/// fields and the fitted body motions.
class ModalSolver {
 public:
  ModalSolver(const Problem& problem, const SolveOptions& options)
      : problem_(problem),
        options_(options),
        eigensolver_(options.eigensolver.value_or(mpi_ranks() > 1 ? SolveOptions::Eigensolver::slepc : SolveOptions::Eigensolver::block)),
        mesh_(problem.mesh),
        stages_(s_, options.progress) {}

  Solution run() {
    stages_.start();
    describe_problem();
    make_grid();
    tie_reference_nodes();
    number_solved_coordinates();
    stages_.done("setup", io::with_commas(static_cast<long long>(n_fe_)) + " FE coordinates on " + io::with_commas(s_.n_cells) +
                              " cells (P" + std::to_string(problem_.order) + "), " + io::with_commas(s_.n_constrained) +
                              " tied or clamped, " + io::with_commas(n_) + " solved");
    choose_shift();
    assemble();
    stages_.done("assembly", io::with_commas(k_entries_) + " non-zeros in K" + assembly_detail_);
    if (options_.keep_matrices) {
      s_.stiffness = ranks_ ? ranks_->gather(0) : K_;
      s_.mass = ranks_ ? ranks_->gather(1) : M_;
    }
    const int wanted = std::max(problem_.expected_rigid, 0) + options_.modes;
    const bool dense = n_ <= kDenseLimit || (2 * wanted >= n_ && n_ <= kDenseAllModesLimit);
    if (dense && ranks_) {  // a few thousand coordinates: solved whole on rank 0
      K_ = ranks_->gather(0), M_ = ranks_->gather(1);
      ranks_.reset();
    }
    // SLEPc's Krylov-Schur needs MUMPS's factor, and under mpirun every factor is MUMPS's: it is
    // the one that factors and solves on all ranks
    const bool mumps = eigensolver_ == SolveOptions::Eigensolver::slepc || mpi_ranks() > 1;
    if (!(dense ? solve_dense() : mumps ? solve_mumps() : solve_cholmod())) return s_;
    select_modes();
    check_accuracy();
    reconstruct_fields();
    fit_rigid_motions();
    stages_.done("fit", "rigid-body motion of " + std::to_string(problem_.references.size()) + " bodies fitted");
    finish();
    return s_;
  }

 private:
  void describe_problem();
  void make_grid();
  void partition();
  void make_curved_mapping();
  std::vector<global_dof_index> coupled_dofs(const ReferenceNode& ref) const;
  void tie_reference_nodes();
  void number_solved_coordinates();
  std::vector<int> row_split() const;
  CellMaps cell_maps() const;
  void extra_entries(Entries& k, Entries& m) const;
  void assemble();
  AssembledRows assemble_on_ranks(const std::vector<dealii::DoFHandler<3>::active_cell_iterator>& cells, const CellMaps& maps,
                                  const std::vector<Solid>& solids, const Entries& extra_k, const Entries& extra_m, int first,
                                  int count);
  double default_shift() const;
  void choose_shift();
  bool solve_dense();
  template <typename Factor>
  void condense(const Factor& factor);
  void fit_operator(Eigen::SparseMatrix<double, Eigen::RowMajor>& g, std::vector<Eigen::Matrix<double, 6, 6>>& gram) const;
  template <typename Factor>
  void calibrate(const Factor& factor);
  template <typename Factor>
  void bound_errors(const Factor& factor);
  void make_rigid_deflation(Eigen::MatrixXd& rigid) const;
  int plan_iteration(Eigen::MatrixXd& rigid, Eigen::MatrixXd& m_rigid);
  void prepend_rigid(const Eigen::MatrixXd& rigid);
  void not_factored(const std::string& why);
  Eigen::MatrixXd stiffness_times(const Eigen::MatrixXd& x) const;
  Eigen::MatrixXd mass_times(const Eigen::MatrixXd& x) const;
  bool solve_cholmod();
  bool solve_mumps();
  template <typename Factor>
  bool iterate(const Factor& factor, const std::string& factor_name, const Eigen::MatrixXd& rigid, const Eigen::MatrixXd& m_rigid,
               int ncv);
  void select_modes();
  void check_accuracy();
  void reconstruct_fields();
  void fit_rigid_motions();
  void finish();

  const Problem& problem_;
  const SolveOptions& options_;
  const SolveOptions::Eigensolver eigensolver_;  ///< options_.eigensolver, or the default of this run
  const MeshData& mesh_;
  Solution s_;
  Stages stages_;
  std::shared_ptr<ModeFields> fields_;
  global_dof_index n_fe_ = 0, n_total_ = 0;
  int n_extra_ = 0;
  int n_ = 0;                               ///< solved coordinates
  std::vector<Point<3>> support_;           ///< support point of each FE coordinate
  std::vector<unsigned> local_component_;   ///< displacement component of each local coordinate
  std::vector<unsigned> component_;         ///< and of each global FE coordinate
  dealii::AffineConstraints<double> constraints_;
  std::vector<int> reduced_;                ///< solved index of each coordinate, −1 when constrained
  std::vector<global_dof_index> subdomain_first_;  ///< under mpirun: the first FE coordinate of each METIS subdomain, then n_fe_
  SpMat K_, M_;                             ///< one process; under mpirun only gathered for the solvers that need them whole
  double k_norm_ = 0.0, m_norm_ = 0.0;      ///< their 1-norms, for the residual check
  long long k_entries_ = 0;                 ///< entries of K
  std::string assembly_detail_;             ///< under mpirun: the cells each rank assembled
  std::unique_ptr<SlepcShiftInvert> ranks_;  ///< under mpirun: K and M as the ranks assembled them, until the solve ends
  Eigen::VectorXd lambda_;
  Eigen::MatrixXd phi_;
  Eigen::VectorXd bound_;                   ///< bound on |λ − λ_exact| of each computed mode
  Eigen::VectorXd residual_norm_;           ///< |K φ − λ M φ| of each mode, from bound_errors() for check_accuracy()
  Eigen::MatrixXd phi_m_phi_;               ///< Φᵀ M Φ, from bound_errors() for check_accuracy()
  int nev_ = 0, count_ = 0;
  std::vector<std::string> warnings_;
  Eigen::MatrixXd extra_values_;            ///< extra coordinates × modes
};

void ModalSolver::describe_problem() {
  s_.order = problem_.order;
  s_.curved = mesh_.curved() && problem_.order == 2;
  s_.n_cells = mesh_.n_cells();
  s_.n_nodes = mesh_.n_nodes();
  s_.expected_rigid = problem_.expected_rigid;
  s_.residual_tolerance = options_.residual_tolerance;
  s_.orthogonality_tolerance = options_.orthogonality_tolerance;
  s_.min_digits_required = options_.min_digits;
  for (const ReferenceNode& r : problem_.mesh_nodes) s_.mesh_node_offset.push_back(r.offset);
  for (const Group& g : mesh_.groups) s_.group_names.push_back(g.name);
  // Nearly incompressible solids lock on low-order tetrahedra: the volumetric strain cannot
  // vanish cell by cell, so the solid is too stiff and its frequencies too high.
  const double locking = problem_.order == 1 ? 0.45 : 0.495;
  for (std::size_t g = 0; g < mesh_.groups.size(); ++g)
    if (problem_.materials[g].poisson_ratio >= locking)
      warnings_.push_back("body '" + mesh_.groups[g].name + "': poisson_ratio = " + io::format_number(problem_.materials[g].poisson_ratio) +
                          " on P" + std::to_string(problem_.order) + " tetrahedra: volumetric locking makes the solid too stiff" +
                          (problem_.order == 1 ? " (use [fem] order = 2)" : " (P2 locks too as nu approaches 0.5)"));
}

/// The triangulation, the DoFs, their support points and displacement components.
void ModalSolver::make_grid() {
  using namespace dealii;
  fields_ = std::make_shared<ModeFields>(problem_.order);
  std::vector<Point<3>> vertices;
  vertices.reserve(mesh_.nodes.size());
  for (const auto& x : mesh_.nodes) vertices.emplace_back(x.x(), x.y(), x.z());
  std::vector<CellData<3>> cells(mesh_.cells.size(), CellData<3>(4));
  for (std::size_t c = 0; c < mesh_.cells.size(); ++c) {
    for (int k = 0; k < 4; ++k) cells[c].vertices[k] = static_cast<unsigned>(mesh_.cells[c][k]);
    cells[c].material_id = static_cast<types::material_id>(mesh_.cell_group[c]);
  }
  fields_->triangulation.create_triangulation(vertices, cells, SubCellData());
  DoFHandler<3>& dof_handler = fields_->dof_handler;
  dof_handler.reinit(fields_->triangulation);
  dof_handler.distribute_dofs(fields_->fe);
  const auto& fe = fields_->fe;
  n_fe_ = dof_handler.n_dofs();
  if (mpi_ranks() > 1) partition();
  if (s_.curved) make_curved_mapping();
  n_extra_ = static_cast<int>(problem_.extra.size());
  n_total_ = n_fe_ + static_cast<global_dof_index>(n_extra_);
  s_.n_fe_dofs = static_cast<int>(n_fe_);
  support_.resize(n_fe_);
  DoFTools::map_dofs_to_support_points(fields_->mapping(), dof_handler, support_);
  local_component_.resize(fe.n_dofs_per_cell());
  for (unsigned k = 0; k < local_component_.size(); ++k) local_component_[k] = fe.system_to_component_index(k).first;
  component_.assign(n_fe_, 0);
  std::vector<global_dof_index> local(fe.n_dofs_per_cell());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) component_[local[k]] = local_component_[k];
  }
}

/// Under mpirun: METIS splits the cells into one subdomain per rank (by their faces, equal
/// counts), and the FE coordinates are numbered subdomain by subdomain, so that rank r's block of
/// rows (row_split()) is the coordinates of its subdomain and only the cells along the
/// subdomains' interfaces touch two ranks' rows. A coordinate on an interface belongs to one of
/// its subdomains (deal.II's DoFTools::get_subdomain_association). The whole mesh stays on rank 0.
void ModalSolver::partition() {
  using namespace dealii;
  const auto ranks = static_cast<unsigned>(mpi_ranks());
  if (fields_->triangulation.n_active_cells() < 2 * ranks) return;  // too few cells: the even split
  GridTools::partition_triangulation(ranks, fields_->triangulation, SparsityTools::Partitioner::metis);
  DoFRenumbering::subdomain_wise(fields_->dof_handler);
  std::vector<types::subdomain_id> owner(n_fe_);
  DoFTools::get_subdomain_association(fields_->dof_handler, owner);
  subdomain_first_.assign(ranks + 1, n_fe_);
  for (global_dof_index i = n_fe_; i-- > 0;) {
    if (owner[i] >= ranks || (i + 1 < n_fe_ && owner[i] > owner[i + 1]))
      throw std::logic_error("partition: the FE coordinates are not numbered subdomain by subdomain");
    subdomain_first_[owner[i]] = i;
  }
  subdomain_first_[0] = 0;
  for (unsigned r = ranks; r-- > 1;) subdomain_first_[r - 1] = std::min(subdomain_first_[r - 1], subdomain_first_[r]);
}

/// The isoparametric map of curved P2 cells: MappingFEField on the displacement's own P2 space,
/// whose vector holds each support point's position, the cell's corner node or the mid-edge
/// node of the line it lies on. Each line is matched to the mesh cell's edge by its two end
/// vertices, not by the local numbering (Gmsh's Tet10 and deal.II's P2 order the edges apart).
void ModalSolver::make_curved_mapping() {
  using namespace dealii;
  const auto& fe = fields_->fe;
  auto& positions = fields_->positions;
  positions.reinit(n_fe_);
  std::vector<global_dof_index> local(fe.n_dofs_per_cell());
  for (const auto& cell : fields_->dof_handler.active_cell_iterators()) {
    const auto c = static_cast<std::size_t>(cell->active_cell_index());
    const std::array<int, 4>& corners = mesh_.cells[c];
    for (unsigned v = 0; v < 4; ++v)
      if (cell->vertex_index(v) != static_cast<unsigned>(corners[v]))
        throw std::logic_error("curved mapping: deal.II renumbered the vertices of cell " + std::to_string(c + 1));
    cell->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) {
      const auto [component, base] = fe.system_to_component_index(k);
      double x = 0.0;
      if (base < 4) {
        x = mesh_.nodes[static_cast<std::size_t>(corners[base])](component);
      } else {
        const auto line = cell->line(base - 4);
        const unsigned a = line->vertex_index(0), b = line->vertex_index(1);
        int edge = -1;
        for (int e = 0; e < 6; ++e) {
          const auto p = static_cast<unsigned>(corners[kCellEdges[e][0]]), q = static_cast<unsigned>(corners[kCellEdges[e][1]]);
          if ((p == a && q == b) || (p == b && q == a)) edge = e;
        }
        if (edge < 0) throw std::logic_error("curved mapping: a line of cell " + std::to_string(c + 1) + " is none of its edges");
        x = mesh_.mid_edge[c][static_cast<std::size_t>(edge)](component);
      }
      positions[local[k]] = x;
    }
  }
  fields_->curved = std::make_unique<MappingFEField<3, 3, Vector<double>>>(fields_->dof_handler, positions);
}

/// The FE coordinates tied to `ref`: every coordinate of its body, those within its hub radius,
/// or those on the faces of its rim, a patch of its rim or its bore (faces on the body's boundary
/// or its interface with another body whose normal is radial about the body's axis, a line along
/// X through its centre). Throws io::InputError for a bore on a solid disc, for a body without
/// the surface, and for a tie whose points lie on one line (it cannot hold the rotation about it).
std::vector<global_dof_index> ModalSolver::coupled_dofs(const ReferenceNode& ref) const {
  using namespace dealii;
  const auto& dof_handler = fields_->dof_handler;
  const auto& fe = fields_->fe;
  const std::string body = "body '" + mesh_.groups[ref.group].name + "'";
  const std::string set_by = ref.key.empty() ? "" : " (" + ref.key + ")";
  const auto radius = [&](const Point<3>& p) { return std::hypot(p[1] - ref.centre.y(), p[2] - ref.centre.z()); };
  std::vector<global_dof_index> coupled, local(fe.n_dofs_per_cell());
  if (ref.tie == Tie::body || ref.tie == Tie::hub_zone) {
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (static_cast<int>(cell->material_id()) == ref.group) {
        cell->get_dof_indices(local);
        for (const auto i : local)
          if (ref.tie == Tie::body || radius(support_[i]) <= ref.hub_radius * (1.0 + 1e-3)) coupled.push_back(i);
      }
  } else {
    struct Face {
      DoFHandler<3>::active_cell_iterator cell;
      unsigned face;
      double r_min, r_max, angle;
    };
    std::vector<Face> faces;
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (static_cast<int>(cell->material_id()) != ref.group) continue;
      for (const unsigned f : cell->face_indices()) {
        if (!cell->face(f)->at_boundary() && static_cast<int>(cell->neighbor(f)->material_id()) == ref.group) continue;
        const auto face = cell->face(f);
        const Tensor<1, 3> normal = cross_product_3d(face->vertex(1) - face->vertex(0), face->vertex(2) - face->vertex(0));
        const Point<3> centroid = face->center();
        Tensor<1, 3> radial;
        radial[1] = centroid[1] - ref.centre.y();
        radial[2] = centroid[2] - ref.centre.z();
        if (radial.norm() < 1e-12 || normal.norm() == 0.0) continue;
        if (std::abs(normal * radial) < 0.9 * normal.norm() * radial.norm()) continue;
        double r_min = 1e300, r_max = 0.0;
        for (unsigned v = 0; v < face->n_vertices(); ++v) {
          r_min = std::min(r_min, radius(face->vertex(v)));
          r_max = std::max(r_max, radius(face->vertex(v)));
        }
        faces.push_back({cell, f, r_min, r_max, std::atan2(radial[2], radial[1])});
      }
    }
    double outer = 0.0, inner = 1e300;
    for (const Face& f : faces) outer = std::max(outer, f.r_max), inner = std::min(inner, f.r_min);
    constexpr double kTolerance = 1e-3;  // relative; the nodes of a cylinder lie on it
    if (ref.tie == Tie::bore && !(inner < outer * (1.0 - kTolerance)))
      throw io::InputError(mesh_.source + ": " + body + " has no bore (its only cylindrical face is its rim): use "
                           "coupling_surface = \"split\", \"rim\" or \"body\"", "fem.coupling_surface");
    const double patch_angle = std::atan2(ref.patch_point.z() - ref.centre.z(), ref.patch_point.y() - ref.centre.y());
    std::vector<global_dof_index> face_dofs;
    for (const Face& f : faces) {
      const bool on_rim = f.r_min >= outer * (1.0 - kTolerance);
      bool take = ref.tie == Tie::bore ? f.r_max <= inner * (1.0 + kTolerance) : on_rim;
      if (take && ref.tie == Tie::rim_patch)
        take = std::abs(std::remainder(f.angle - patch_angle, 2.0 * M_PI)) <= ref.patch_half_angle;
      if (!take) continue;
      face_dofs.resize(fe.n_dofs_per_face(f.face));
      f.cell->face(f.face)->get_dof_indices(face_dofs);
      coupled.insert(coupled.end(), face_dofs.begin(), face_dofs.end());
    }
  }
  std::sort(coupled.begin(), coupled.end());
  coupled.erase(std::unique(coupled.begin(), coupled.end()), coupled.end());
  const std::string refine = ref.tie == Tie::rim_patch ? "raise fem.patch_pitches or fem.curvature_elements, or choose a smaller element size"
                             : ref.tie == Tie::hub_zone ? "raise fem.hub_radius or choose a smaller element size"
                                                        : "check the mesh";
  if (coupled.empty())
    throw io::InputError(mesh_.source + ": " + body + ": its " + to_string(ref.tie) + set_by + " holds no FE node to tie '" +
                             ref.name + "' to: " + refine,
                         ref.key);
  // The tied points must span a plane, or the node's rotation about their line is free.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto i : coupled) mean += Eigen::Vector3d(support_[i][0], support_[i][1], support_[i][2]);
  mean /= static_cast<double>(coupled.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto i : coupled) {
    const Eigen::Vector3d d = Eigen::Vector3d(support_[i][0], support_[i][1], support_[i][2]) - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  if (!(spread(1) > 1e-8 * spread(2)))
    throw io::InputError(mesh_.source + ": " + body + ": the FE nodes of its " + to_string(ref.tie) + set_by +
                             " lie on one line, so the tie of '" + ref.name + "' cannot hold the rotation about it: " + refine,
                         ref.key);
  return coupled;
}

/// Reference nodes as RBE2 constraint lines u_i = u_R + θ_R × (x_i − c), and the clamps. The
/// input checks of the coupling geometry happen here, before any assembly.
void ModalSolver::tie_reference_nodes() {
  std::vector<int> owner(n_fe_, -1);
  std::vector<const ReferenceNode*> nodes;
  for (const auto& r : problem_.references) nodes.push_back(&r);
  for (const auto& r : problem_.mesh_nodes) nodes.push_back(&r);
  for (std::size_t r = 0; r < nodes.size(); ++r) {
    const ReferenceNode& ref = *nodes[r];
    const global_dof_index base = n_fe_ + static_cast<global_dof_index>(ref.offset);
    for (const global_dof_index i : coupled_dofs(ref)) {
      if (owner[i] >= 0) {
        const ReferenceNode& other = *nodes[static_cast<std::size_t>(owner[i])];
        if (other.group == ref.group)
          throw io::InputError(mesh_.source + ": body '" + mesh_.groups[ref.group].name + "': its " + to_string(other.tie) +
                                   " and its " + to_string(ref.tie) + " share FE nodes" +
                                   (other.tie == Tie::hub_zone ? ": fem.hub_radius reaches the teeth; choose a smaller one" : ""),
                               other.tie == Tie::hub_zone ? "fem.hub_radius" : "");
        throw io::InputError(mesh_.source + ": bodies '" + mesh_.groups[other.group].name + "' and '" +
                             mesh_.groups[ref.group].name + "' share nodes on their coupling surfaces");
      }
      owner[i] = static_cast<int>(r);
      const double rx = support_[i][0] - ref.centre.x(), ry = support_[i][1] - ref.centre.y(), rz = support_[i][2] - ref.centre.z();
      constraints_.add_line(i);
      switch (component_[i]) {
        case 0:  // u_x + θ_y r_z − θ_z r_y
          constraints_.add_entries(i, {{base + 0, 1.0}, {base + 4, rz}, {base + 5, -ry}});
          break;
        case 1:  // u_y + θ_z r_x − θ_x r_z
          constraints_.add_entries(i, {{base + 1, 1.0}, {base + 5, rx}, {base + 3, -rz}});
          break;
        default:  // u_z + θ_x r_y − θ_y r_x
          constraints_.add_entries(i, {{base + 2, 1.0}, {base + 3, ry}, {base + 4, -rx}});
      }
    }
  }
  if (problem_.clamped)
    for (global_dof_index i = 0; i < n_fe_; ++i)
      if (owner[i] < 0 && problem_.clamped(Eigen::Vector3d(support_[i][0], support_[i][1], support_[i][2]))) constraints_.add_line(i);
  constraints_.close();
  s_.n_constrained = static_cast<int>(constraints_.n_constraints());
}

void ModalSolver::number_solved_coordinates() {
  reduced_.assign(n_total_, -1);
  n_ = 0;
  for (global_dof_index i = 0; i < n_total_; ++i)
    if (!constraints_.is_constrained(i)) reduced_[i] = n_++;
  s_.n_dofs = n_;
}

/// Under mpirun: the first solved row of each rank, then n_ (assembled_rows.hpp). Rank r's rows
/// are the solved coordinates of METIS subdomain r (partition()); the last rank's also the
/// reference and extra coordinates, numbered after the FE ones.
std::vector<int> ModalSolver::row_split() const {
  const int ranks = mpi_ranks();
  if (subdomain_first_.empty()) return even_row_split(n_ - n_extra_, n_, ranks);
  std::vector<int> firsts(static_cast<std::size_t>(ranks) + 1, n_);
  firsts[0] = 0;
  int solved = 0;
  global_dof_index i = 0;
  for (int r = 1; r < ranks; ++r) {
    for (; i < subdomain_first_[static_cast<std::size_t>(r)]; ++i) solved += reduced_[i] >= 0;
    firsts[static_cast<std::size_t>(r)] = solved;
  }
  return firsts;
}

/// How the local coordinates of each cell (in the order of the active cells) enter the solved
/// ones: tied coordinates through their RBE2 lines, clamped ones into none.
CellMaps ModalSolver::cell_maps() const {
  CellMaps maps;
  maps.dofs = fields_->fe.n_dofs_per_cell();
  const std::size_t entries = static_cast<std::size_t>(fields_->triangulation.n_active_cells()) * maps.dofs;
  maps.start.reserve(entries + 1);
  maps.index.reserve(entries);
  maps.weight.reserve(entries);
  std::vector<global_dof_index> local(maps.dofs);
  for (const auto& cell : fields_->dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(local);
    for (const global_dof_index i : local) {
      if (reduced_[i] >= 0) {
        maps.index.push_back(reduced_[i]);
        maps.weight.push_back(1.0);
      } else if (const auto* line = constraints_.get_constraint_entries(i)) {
        for (const auto& [column, weight] : *line) {
          if (reduced_[column] < 0) throw std::logic_error("cell_maps: coordinate " + std::to_string(i) + " is tied to a constrained one");
          maps.index.push_back(reduced_[column]);
          maps.weight.push_back(weight);
        }
      }
      maps.start.push_back(static_cast<int>(maps.index.size()));
    }
  }
  return maps;
}

/// The springs and inertias of the extra coordinates, as solved entries (symmetric).
void ModalSolver::extra_entries(Entries& k, Entries& m) const {
  for (int a = 0; a < n_extra_; ++a) {
    const int ra = reduced_[n_fe_ + a];
    for (int b = 0; b < n_extra_; ++b)
      if (problem_.extra_stiffness(a, b) != 0.0 || problem_.extra_stiffness(b, a) != 0.0) {
        k.row.push_back(ra);
        k.column.push_back(reduced_[n_fe_ + b]);
        k.value.push_back(0.5 * (problem_.extra_stiffness(a, b) + problem_.extra_stiffness(b, a)));
      }
    if (problem_.extra_mass(a) != 0.0) m.row.push_back(ra), m.column.push_back(ra), m.value.push_back(problem_.extra_mass(a));
  }
}

/// K and M on the solved coordinates (row_assembly.hpp): on one process all rows from the
/// triangulation, into K_ and M_; under mpirun each rank its own rows, from the cells rank 0
/// sends it (assemble_on_ranks()), straight into the PETSc matrices of ranks_. No process then
/// holds the whole K or M. Then the totals: the bodies' masses and the check of folded cells.
void ModalSolver::assemble() {
  const CellMaps maps = cell_maps();
  Entries extra_k, extra_m;
  extra_entries(extra_k, extra_m);
  std::vector<Solid> solids;
  for (const lumped::Material& m : problem_.materials) solids.push_back({m.youngs_modulus, m.poisson_ratio, m.density});
  std::vector<dealii::DoFHandler<3>::active_cell_iterator> cells;
  for (const auto& cell : fields_->dof_handler.active_cell_iterators()) cells.push_back(cell);
  AssembledRows totals;
  const auto keep_totals = [&](const AssembledRows& a) {
    totals.body_mass = a.body_mass;
    totals.folded = a.folded, totals.first_folded = a.first_folded;
    totals.k_norm = a.k_norm, totals.m_norm = a.m_norm, totals.k_entries = a.k_entries;
  };
  if (mpi_ranks() > 1) {
    ranks_ = std::make_unique<SlepcShiftInvert>(row_split(), s_.shift, [&](int first, int count) {
      AssembledRows mine = assemble_on_ranks(cells, maps, solids, extra_k, extra_m, first, count);
      reduce_totals(mine);
      keep_totals(mine);
      return mine;
    });
  } else {
    std::vector<int> index(cells.size());
    std::iota(index.begin(), index.end(), 0);
    AssembledRows a = assemble_rows(cells, std::vector<char>(cells.size(), 1), index, maps, fields_->mapping(), fields_->fe,
                                    fields_->quadrature(), solids, n_, 0, n_, n_ - n_extra_, extra_k, extra_m);
    keep_totals(a);
    // symmetric: the compressed rows are the compressed columns
    const auto to_matrix = [&](CompressedRows& rows, SpMat& out) {
      out.resize(n_, n_);
      out.resizeNonZeros(static_cast<Eigen::Index>(rows.columns.size()));
      std::copy(rows.pointers.begin(), rows.pointers.end(), out.outerIndexPtr());
      std::copy(rows.columns.begin(), rows.columns.end(), out.innerIndexPtr());
      std::copy(rows.values.begin(), rows.values.end(), out.valuePtr());
      rows = CompressedRows();
    };
    to_matrix(a.k, K_);
    to_matrix(a.m, M_);
  }
  s_.body_mass = totals.body_mass;
  k_norm_ = totals.k_norm, m_norm_ = totals.m_norm, k_entries_ = totals.k_entries;
  // check_mesh() tests det J on its own points; this is the solver's quadrature itself.
  if (totals.folded > 0)
    throw io::InputError(mesh_.source + ": " + std::to_string(totals.folded) + " cells have det J <= 0 at a quadrature point of the FE "
                         "integration, the first is cell " + std::to_string(totals.first_folded + 1) + " of physical volume '" +
                         mesh_.groups[static_cast<std::size_t>(mesh_.cell_group[static_cast<std::size_t>(totals.first_folded)])].name + "'");
}

/// Rank 0's part of the assembly under mpirun: each rank gets, as a batch of separate cells, the
/// cells that touch its FE rows (a cell on the interface between two subdomains goes to both);
/// a cell whose coordinates are all tied, to the last rank, which holds the reference
/// coordinates. The others' tied cells reach the reference rows through merge_reference_rows().
/// Each cell counts (its mass, and its entries among the reference coordinates) on the first of
/// its ranks. Rank 0 assembles its own batch as the others do theirs.
AssembledRows ModalSolver::assemble_on_ranks(const std::vector<dealii::DoFHandler<3>::active_cell_iterator>& cells, const CellMaps& maps,
                                             const std::vector<Solid>& solids, const Entries& extra_k, const Entries& extra_m,
                                             int first, int count) {
  const int ranks = mpi_ranks();
  const unsigned dofs = maps.dofs;
  const std::vector<int> firsts = row_split();
  const int reference_first = n_ - n_extra_;  // the reference and extra coordinates: the last rank's rows
  const auto rank_of = [&](int row) { return static_cast<int>(std::upper_bound(firsts.begin(), firsts.end(), row) - firsts.begin()) - 1; };
  std::vector<std::vector<std::pair<int, char>>> cells_of(static_cast<std::size_t>(ranks));  // (cell, counted here)
  std::vector<int> touched;
  long long shared = 0;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    touched.clear();
    bool tied = false;
    for (int e = maps.start[c * dofs]; e < maps.start[(c + 1) * dofs]; ++e) {
      const int i = maps.index[static_cast<std::size_t>(e)];
      if (i < reference_first)
        touched.push_back(rank_of(i));
      else
        tied = true;
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    if (touched.empty()) touched.push_back(tied ? ranks - 1 : 0);  // tied whole; or clamped whole: no rows, but its mass counts
    for (const int r : touched) cells_of[static_cast<std::size_t>(r)].emplace_back(static_cast<int>(c), r == touched.front());
    shared += touched.size() > 1;
  }
  s_.rows_per_rank.clear(), s_.cells_per_rank.clear();
  assembly_detail_ = ", on " + std::to_string(ranks) + " MPI ranks (" + (subdomain_first_.empty() ? "rows split evenly" : "METIS subdomains") +
                     "): rows per rank";
  for (int r = 0; r < ranks; ++r) {
    s_.rows_per_rank.push_back(firsts[static_cast<std::size_t>(r) + 1] - firsts[static_cast<std::size_t>(r)]);
    assembly_detail_ += " " + io::with_commas(s_.rows_per_rank.back());
  }
  assembly_detail_ += ", cells per rank";
  for (const auto& list : cells_of) {
    s_.cells_per_rank.push_back(static_cast<long long>(list.size()));
    assembly_detail_ += " " + io::with_commas(s_.cells_per_rank.back());
  }
  s_.cells_on_several_ranks = shared;
  assembly_detail_ += " (" + io::with_commas(shared) + " of " + io::with_commas(static_cast<long long>(cells.size())) + " on two or more)";
  const auto batch = [&](int r) {
    CellBatch b;
    b.order = problem_.order;
    b.curved = fields_->curved != nullptr;
    b.solids = solids;
    b.reference_first = reference_first;
    b.maps.dofs = dofs;
    std::vector<global_dof_index> local(dofs);
    for (const auto& [c, counted] : cells_of[static_cast<std::size_t>(r)]) {
      const auto& cell = cells[static_cast<std::size_t>(c)];
      b.group.push_back(static_cast<int>(cell->material_id()));
      b.cell_index.push_back(c);
      b.counted.push_back(counted);
      for (unsigned v = 0; v < 4; ++v)
        for (unsigned d = 0; d < 3; ++d) b.corners.push_back(cell->vertex(v)[d]);
      if (b.curved) {
        cell->get_dof_indices(local);
        for (const global_dof_index i : local) b.positions.push_back(fields_->positions[i]);
      }
      for (unsigned i = 0; i < dofs; ++i) {
        const auto at = static_cast<std::size_t>(c) * dofs + i;
        for (int e = maps.start[at]; e < maps.start[at + 1]; ++e) {
          b.maps.index.push_back(maps.index[static_cast<std::size_t>(e)]);
          b.maps.weight.push_back(maps.weight[static_cast<std::size_t>(e)]);
        }
        b.maps.start.push_back(static_cast<int>(b.maps.index.size()));
      }
    }
    const auto rows_of_rank = [&](const Entries& all, Entries& into) {
      for (std::size_t p = 0; p < all.row.size(); ++p)
        if (rank_of(all.row[p]) == r) into.row.push_back(all.row[p]), into.column.push_back(all.column[p]), into.value.push_back(all.value[p]);
    };
    rows_of_rank(extra_k, b.extra_k);
    rows_of_rank(extra_m, b.extra_m);
    return b;
  };
  // Every batch within MPI's int counts, or none sent: a rank that got its cells would go on to
  // the collective calls after them and wait there. A bound on send_cells()'s arrays (the extra
  // entries are a few hundred).
  for (int r = 1; r < ranks; ++r) {
    const auto& list = cells_of[static_cast<std::size_t>(r)];
    long long entries = 0;
    for (const auto& cell : list) entries += maps.start[(cell.first + 1) * dofs] - maps.start[cell.first * dofs];
    const auto n_cells = static_cast<long long>(list.size());
    const long long ints = 3 * n_cells + n_cells * dofs + entries, reals = 12 * n_cells + (fields_->curved ? n_cells * dofs : 0) + entries;
    if (std::max(ints, reals) + 2 * static_cast<long long>(extra_k.row.size() + extra_m.row.size() + solids.size()) + 64 > INT_MAX) {
      for (int rest = 1; rest < ranks; ++rest) send_no_cells(rest);
      throw std::runtime_error("the cells of rank " + std::to_string(r) + " are more than 2^31 numbers: use more ranks");
    }
  }
  for (int r = 1; r < ranks; ++r) {
    try {
      send_cells(batch(r), r);
    } catch (const std::runtime_error&) {
      for (int rest = r + 1; rest < ranks; ++rest) send_no_cells(rest);
      throw;
    }
  }
  return assemble_batch(batch(0), n_, first, count);
}

/// −(0.2 · 2π f_estimate)²: well below the first flexible mode, far enough from the rigid ones.
double ModalSolver::default_shift() const {
  const double f_estimate = problem_.frequency_estimate_hz > 0.0 ? problem_.frequency_estimate_hz : 100.0;
  return -std::pow(0.2 * 2.0 * M_PI * f_estimate, 2);
}

void ModalSolver::choose_shift() { s_.shift = options_.shift < 0.0 ? options_.shift : default_shift(); }

/// Few coordinates (a mesh coarse or tied nearly whole): all modes by a dense solve.
bool ModalSolver::solve_dense() {
  s_.solver = "Eigen dense generalized symmetric solver (all modes)";
  const Eigen::MatrixXd k_dense = K_, m_dense = M_;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(k_dense, m_dense);
  if (dense.info() != Eigen::Success) {
    s_.message = "the dense eigen-solve failed (M not positive definite?)";
    return false;
  }
  lambda_ = dense.eigenvalues();
  phi_ = dense.eigenvectors();
  nev_ = n_;
  s_.n_requested = s_.n_converged = n_;
  s_.n_asked = options_.modes;
  stages_.done("dense eigen-solve", std::to_string(n_) + " modes");
  const Eigen::LDLT<Eigen::MatrixXd> factor(k_dense - s_.shift * m_dense);
  if (options_.condense) {
    condense(factor);
    calibrate(factor);
  }
  bound_errors(factor);
  return true;
}

/// Static condensation onto the extra coordinates, K_ee − K_ei K_ii⁻¹ K_ie, minus the springs,
/// with the factor of A = K − σM that the modal solve has. With X = A⁻¹E (E: the unit columns of
/// the extra coordinates) and F = X_ee, A_ii⁻¹b = z_i − X_i F⁻¹ z_e for z = A⁻¹[b; 0]; K_ii Y =
/// K_ie is then solved by refinement on that (contraction |σ| / (λ_ii + |σ|) per round, λ_ii the
/// interior's fixed-interface eigenvalues), so no mass is left in the result.
template <typename Factor>
void ModalSolver::condense(const Factor& factor) {
  std::vector<int> row(static_cast<std::size_t>(n_extra_));
  for (int a = 0; a < n_extra_; ++a) row[static_cast<std::size_t>(a)] = reduced_[n_fe_ + a];
  for (int r : row)
    if (r < 0) return;  // a constrained extra coordinate: nothing to condense onto
  const auto zero_extra_rows = [&](Eigen::MatrixXd& v) {
    for (int r : row) v.row(r).setZero();
  };
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n_, n_extra_);
  for (int a = 0; a < n_extra_; ++a) e(row[static_cast<std::size_t>(a)], a) = 1.0;
  const Eigen::MatrixXd x = factor.solve(e);
  Eigen::MatrixXd k_ie = stiffness_times(e);  // the columns of K at the extra coordinates
  Eigen::MatrixXd f(n_extra_, n_extra_), k_ee(n_extra_, n_extra_);
  for (int a = 0; a < n_extra_; ++a)
    for (int b = 0; b < n_extra_; ++b) {
      f(a, b) = x(row[static_cast<std::size_t>(a)], b);
      k_ee(a, b) = k_ie(row[static_cast<std::size_t>(a)], b);
    }
  const Eigen::LDLT<Eigen::MatrixXd> f_factor(f);
  const auto solve_interior = [&](const Eigen::MatrixXd& b) {  // A_ii⁻¹ b, b with zero extra rows
    const Eigen::MatrixXd z = factor.solve(b);
    Eigen::MatrixXd z_e(n_extra_, b.cols());
    for (int a = 0; a < n_extra_; ++a) z_e.row(a) = z.row(row[static_cast<std::size_t>(a)]);
    Eigen::MatrixXd y = z - x * f_factor.solve(z_e);
    zero_extra_rows(y);
    return y;
  };
  zero_extra_rows(k_ie);  // their interior rows
  Eigen::MatrixXd y = solve_interior(k_ie);
  const double scale = std::max(k_ie.norm(), 1e-300);
  int rounds = 0;
  for (; rounds < 20; ++rounds) {
    Eigen::MatrixXd residual = k_ie - stiffness_times(y);
    zero_extra_rows(residual);
    if (residual.norm() <= 1e-12 * scale) break;
    y += solve_interior(residual);
  }
  const Eigen::MatrixXd schur = k_ee - k_ie.transpose() * y;
  const Eigen::MatrixXd k = schur - problem_.extra_stiffness;
  s_.condensed_stiffness = 0.5 * (k + k.transpose());
  stages_.done("condensation", std::to_string(n_extra_) + " extra coordinates, " + std::to_string(rounds) +
                                   " refinement rounds of " + std::to_string(n_extra_) + " solves");
}

/// Per reference node r the rows 6r … 6r+5 of the fit operator F = A_r⁻¹ ∫ρ Gᵀ N dV (the
/// mass-weighted least-squares rigid motion of its body, as fit_rigid_motions() computes it), on
/// the solved coordinates (tied coordinates through their constraint lines), and A_r.
void ModalSolver::fit_operator(Eigen::SparseMatrix<double, Eigen::RowMajor>& g, std::vector<Eigen::Matrix<double, 6, 6>>& gram) const {
  using namespace dealii;
  const auto& fe = fields_->fe;
  const QGaussSimplex<3> quadrature = fields_->quadrature();
  FEValues<3> values(fields_->mapping(), fe, quadrature, update_values | update_quadrature_points | update_JxW_values);
  const unsigned dofs = fe.n_dofs_per_cell();
  std::vector<int> reference_of_group(mesh_.groups.size(), -1);
  for (std::size_t r = 0; r < problem_.references.size(); ++r)
    reference_of_group[static_cast<std::size_t>(problem_.references[r].group)] = static_cast<int>(r);
  const std::size_t n_ref = problem_.references.size();
  gram.assign(n_ref, Eigen::Matrix<double, 6, 6>::Zero());
  std::vector<Eigen::Matrix<double, 6, 1>> b(n_fe_, Eigen::Matrix<double, 6, 1>::Zero());
  std::vector<int> owner(n_fe_, -1);
  std::vector<global_dof_index> local(dofs);
  for (const auto& cell : fields_->dof_handler.active_cell_iterators()) {
    const int r = reference_of_group[cell->material_id()];
    if (r < 0) continue;
    const ReferenceNode& ref = problem_.references[static_cast<std::size_t>(r)];
    const double rho = problem_.materials[cell->material_id()].density;
    values.reinit(cell);
    cell->get_dof_indices(local);
    for (unsigned q = 0; q < quadrature.size(); ++q) {
      const double w = rho * values.JxW(q);
      const Point<3>& x = values.quadrature_point(q);
      const Eigen::Vector3d d(x[0] - ref.centre.x(), x[1] - ref.centre.y(), x[2] - ref.centre.z());
      const Eigen::Matrix<double, 3, 6> gq = rigid_motion(d);
      gram[static_cast<std::size_t>(r)].noalias() += w * gq.transpose() * gq;
      for (unsigned i = 0; i < dofs; ++i) {
        b[local[i]].noalias() += w * values.shape_value(i, q) * gq.row(local_component_[i]).transpose();
        owner[local[i]] = r;
      }
    }
  }
  std::vector<Eigen::Triplet<double>> triplets;
  for (global_dof_index i = 0; i < n_fe_; ++i) {
    if (owner[i] < 0) continue;
    const Eigen::Matrix<double, 6, 1> f = gram[static_cast<std::size_t>(owner[i])].ldlt().solve(b[i]);
    const int row = 6 * owner[i];
    if (reduced_[i] >= 0) {
      for (int a = 0; a < 6; ++a) triplets.emplace_back(row + a, reduced_[i], f(a));
    } else if (const auto* entries = constraints_.get_constraint_entries(i)) {
      for (const auto& [j, c] : *entries)
        if (reduced_[j] >= 0)
          for (int a = 0; a < 6; ++a) triplets.emplace_back(row + a, reduced_[j], c * f(a));
    }
  }
  g.resize(6 * static_cast<Eigen::Index>(n_ref), n_);
  g.setFromTriplets(triplets.begin(), triplets.end());
}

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
template <typename Factor>
void ModalSolver::calibrate(const Factor& factor) {
  const int n_ref = static_cast<int>(problem_.references.size());
  const int n_mesh = static_cast<int>(problem_.mesh_vectors.size());
  if (n_ref == 0 || n_mesh == 0) return;
  for (int a = 0; a < n_extra_; ++a)
    if (reduced_[n_fe_ + a] < 0) return;  // a constrained extra coordinate: no calibration
  // Retained r: the extra coordinates of no node (engine, load).
  std::vector<bool> on_node(static_cast<std::size_t>(n_extra_), false);
  for (const auto* nodes : {&problem_.references, &problem_.mesh_nodes})
    for (const ReferenceNode& node : *nodes)
      for (int c = 0; c < 6; ++c) on_node[static_cast<std::size_t>(node.offset + c)] = true;
  std::vector<int> r_extra, r_row;
  for (int a = 0; a < n_extra_; ++a)
    if (!on_node[static_cast<std::size_t>(a)]) r_extra.push_back(a), r_row.push_back(reduced_[n_fe_ + a]);
  const int n_r = static_cast<int>(r_row.size());
  const auto zero_r = [&](Eigen::MatrixXd& v) {
    for (int row : r_row) v.row(row).setZero();
  };
  // Interior solves with A = K − σM bordered on r: A_uu⁻¹b = z − X_r F⁻¹ z_r, z = A⁻¹b.
  Eigen::MatrixXd e_r = Eigen::MatrixXd::Zero(n_, n_r);
  for (int k = 0; k < n_r; ++k) e_r(r_row[static_cast<std::size_t>(k)], k) = 1.0;
  const Eigen::MatrixXd x_r = factor.solve(e_r);
  Eigen::MatrixXd f_rr(n_r, n_r);
  for (int a = 0; a < n_r; ++a) f_rr.row(a) = x_r.row(r_row[static_cast<std::size_t>(a)]);
  const Eigen::LDLT<Eigen::MatrixXd> f_factor(f_rr);
  const auto solve_a = [&](const Eigen::MatrixXd& rhs) {
    const Eigen::MatrixXd z = factor.solve(rhs);
    Eigen::MatrixXd z_r(n_r, rhs.cols());
    for (int a = 0; a < n_r; ++a) z_r.row(a) = z.row(r_row[static_cast<std::size_t>(a)]);
    Eigen::MatrixXd y = n_r ? Eigen::MatrixXd(z - x_r * f_factor.solve(z_r)) : z;
    zero_r(y);
    return y;
  };
  // The fit operator, the regularisation W = ω² A_b per body and its Woodbury pieces.
  Eigen::SparseMatrix<double, Eigen::RowMajor> g;
  std::vector<Eigen::Matrix<double, 6, 6>> gram;
  fit_operator(g, gram);
  const double omega2 = 25.0 * std::abs(s_.shift);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(6 * n_ref, 6 * n_ref);
  for (int b = 0; b < n_ref; ++b) w.block<6, 6>(6 * b, 6 * b) = omega2 * gram[static_cast<std::size_t>(b)];
  const Eigen::MatrixXd gt = Eigen::MatrixXd(g.transpose());
  // K without the meshes, applied: K y − Σ k b (bᵀy).
  std::vector<Eigen::VectorXd> b_solved;
  for (int i = 0; i < n_mesh; ++i) {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n_);
    for (int a = 0; a < n_extra_; ++a) b(reduced_[n_fe_ + a]) = problem_.mesh_vectors[static_cast<std::size_t>(i)](a);
    b_solved.push_back(b);
  }
  const auto k_nm = [&](const Eigen::MatrixXd& y) {
    Eigen::MatrixXd out = stiffness_times(y);
    for (int i = 0; i < n_mesh; ++i) out -= problem_.mesh_stiffness[static_cast<std::size_t>(i)] * b_solved[static_cast<std::size_t>(i)] * (b_solved[static_cast<std::size_t>(i)].transpose() * y);
    return out;
  };
  // (A_uu − Σ k b bᵀ + GᵀWG)⁻¹ by Woodbury with U = [B, Gᵀ], C = diag(−k, W): the preconditioner
  // of the refinement differs from K_reg by −σM only.
  Eigen::MatrixXd u(n_, n_mesh + 6 * n_ref);
  for (int i = 0; i < n_mesh; ++i) u.col(i) = b_solved[static_cast<std::size_t>(i)];
  u.rightCols(6 * n_ref) = gt;
  zero_r(u);
  const Eigen::MatrixXd z_u = solve_a(u);
  Eigen::MatrixXd c_inv = Eigen::MatrixXd::Zero(n_mesh + 6 * n_ref, n_mesh + 6 * n_ref);
  for (int i = 0; i < n_mesh; ++i) c_inv(i, i) = -1.0 / problem_.mesh_stiffness[static_cast<std::size_t>(i)];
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
  // The node each mesh side acts on: its mesh node, or its only node.
  std::vector<int> mesh_node(static_cast<std::size_t>(n_ref));
  for (int b = 0; b < n_ref; ++b)
    mesh_node[static_cast<std::size_t>(b)] = problem_.mesh_nodes.empty() ? problem_.references[static_cast<std::size_t>(b)].offset
                                                                          : problem_.mesh_nodes[static_cast<std::size_t>(b)].offset;
  // Right-hand sides [K_ur, Gᵀ, E_m] (the meshes' b_i live on the E_m coordinates).
  const int n_rhs = n_r + 6 * n_ref + 6 * n_ref;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n_, n_rhs);
  {
    Eigen::MatrixXd k_ur = k_nm(e_r);
    zero_r(k_ur);
    rhs.leftCols(n_r) = k_ur;
    rhs.middleCols(n_r, 6 * n_ref) = gt;
    for (int b = 0; b < n_ref; ++b)
      for (int c = 0; c < 6; ++c) rhs(reduced_[n_fe_ + mesh_node[static_cast<std::size_t>(b)] + c], n_r + 6 * n_ref + 6 * b + c) = 1.0;
    zero_r(rhs);
  }
  // Refinement until the largest column residual (relative to its column) is below 1e-9 or
  // falls no more (the round-off floor of the regularised operator is near 1e-9).
  Eigen::MatrixXd y = solve_reg_a(rhs);
  const Eigen::VectorXd scale = rhs.colwise().norm().transpose().cwiseMax(1e-300);
  int rounds = 0;
  double last = 1e300;
  for (; rounds < 30; ++rounds) {
    const Eigen::MatrixXd residual = rhs - k_reg(y);
    const double worst = (residual.colwise().norm().transpose().array() / scale.array()).maxCoeff();
    if (worst <= 1e-9 || worst > 0.5 * last) break;
    last = worst;
    y += solve_reg_a(residual);
  }
  s_.calibration_residual = std::min(last, (rhs - k_reg(y)).colwise().norm().cwiseQuotient(scale.transpose()).maxCoeff());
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
    for (int c = 0; c < 6; ++c) place.push_back(problem_.references[static_cast<std::size_t>(b)].offset + c);
  const int n_p = static_cast<int>(place.size());
  Eigen::MatrixXd k(n_p, n_p);
  k.topLeftCorner(n_r, n_r) = s_r + d.transpose() * h_inv * d;
  k.topRightCorner(n_r, 6 * n_ref) = d.transpose() * h_inv;
  k.bottomLeftCorner(6 * n_ref, n_r) = h_inv * d;
  k.bottomRightCorner(6 * n_ref, 6 * n_ref) = h_inv - w;
  const int n_fit = n_extra_ - 6 * static_cast<int>(problem_.mesh_nodes.size());
  s_.calibrated_structure = Eigen::MatrixXd::Zero(n_fit, n_fit);
  for (int a = 0; a < n_p; ++a)
    for (int c = 0; c < n_p; ++c) s_.calibrated_structure(place[static_cast<std::size_t>(a)], place[static_cast<std::size_t>(c)]) = 0.5 * (k(a, c) + k(c, a));
  // Per body: transfer and compliance at the node its mesh acts on.
  const Eigen::MatrixXd y_g_h = y_g * h_inv;  // X's q columns
  const Eigen::MatrixXd p_e = y_e - y_g_h * (g * y_e);
  s_.mesh_transfer.assign(static_cast<std::size_t>(n_ref), Eigen::Matrix<double, 6, 6>::Zero());
  s_.mesh_compliance.assign(static_cast<std::size_t>(n_ref), Eigen::Matrix<double, 6, 6>::Zero());
  for (int b = 0; b < n_ref; ++b)
    for (int c = 0; c < 6; ++c) {
      const int row = reduced_[n_fe_ + mesh_node[static_cast<std::size_t>(b)] + c];
      s_.mesh_transfer[static_cast<std::size_t>(b)].row(c) = y_g_h.block(row, 6 * b, 1, 6);
      s_.mesh_compliance[static_cast<std::size_t>(b)].row(c) = p_e.block(row, 6 * b, 1, 6);
    }
  for (auto& c : s_.mesh_compliance) c = (0.5 * (c + c.transpose())).eval();
  // How far the per-mesh form is from exact: cross compliance between meshes, leaking vectors.
  // b_i = E_m β_i (β_i: w_i on the mesh-node coordinates), so P b_i = p_e β_i.
  Eigen::MatrixXd beta = Eigen::MatrixXd::Zero(6 * n_ref, n_mesh), b_all(n_, n_mesh);
  for (int i = 0; i < n_mesh; ++i) {
    b_all.col(i) = b_solved[static_cast<std::size_t>(i)];
    for (int b = 0; b < n_ref; ++b)
      for (int c = 0; c < 6; ++c) beta(6 * b + c, i) = b_all(reduced_[n_fe_ + mesh_node[static_cast<std::size_t>(b)] + c], i);
  }
  const Eigen::MatrixXd cc = b_all.transpose() * (p_e * beta);
  const Eigen::MatrixXd v_q = h_inv * (y_g.transpose() * b_all);  // the q part of Xᵀb
  s_.mesh_cross_compliance = s_.mesh_vector_leak = 0.0;
  for (int i = 0; i < n_mesh; ++i) {
    for (int j = 0; j < n_mesh; ++j)
      if (i != j) s_.mesh_cross_compliance = std::max(s_.mesh_cross_compliance, std::abs(cc(i, j)) / std::sqrt(std::abs(cc(i, i) * cc(j, j))));
    double own = 0.0, all = v_q.col(i).squaredNorm();
    for (const int b : problem_.mesh_bodies[static_cast<std::size_t>(i)]) own += v_q.col(i).segment<6>(6 * b).squaredNorm();
    if (all > 0.0) s_.mesh_vector_leak = std::max(s_.mesh_vector_leak, std::sqrt(std::max(all - own, 0.0) / all));
  }
  stages_.done("calibration", std::to_string(n_rhs) + " right-hand sides, " + std::to_string(rounds) +
                                  " refinement rounds: the FE stiffness on the bodies' fitted motions");
}

/// The rigid-body modes of each connected piece of free elastic bodies, M-orthonormal
/// (solved coordinates × 6 pieces).
void ModalSolver::make_rigid_deflation(Eigen::MatrixXd& rigid) const {
  const std::vector<int> piece = piece_of_cell(mesh_);
  const int n_pieces = piece.empty() ? 0 : *std::max_element(piece.begin(), piece.end()) + 1;
  std::vector<int> piece_of_dof(n_fe_, 0);
  std::vector<Eigen::Vector3d> centre(static_cast<std::size_t>(n_pieces), Eigen::Vector3d::Zero());
  std::vector<int> count_of(static_cast<std::size_t>(n_pieces), 0);
  std::vector<global_dof_index> local(fields_->fe.n_dofs_per_cell());
  int c = 0;
  for (const auto& cell : fields_->dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(local);
    for (const auto i : local) piece_of_dof[i] = piece[static_cast<std::size_t>(c)];
    ++c;
  }
  for (global_dof_index i = 0; i < n_fe_; ++i) {
    const auto p = static_cast<std::size_t>(piece_of_dof[i]);
    centre[p] += Eigen::Vector3d(support_[i][0], support_[i][1], support_[i][2]);
    ++count_of[p];
  }
  for (int p = 0; p < n_pieces; ++p) centre[static_cast<std::size_t>(p)] /= std::max(count_of[static_cast<std::size_t>(p)], 1);
  rigid = Eigen::MatrixXd::Zero(n_, 6 * n_pieces);
  for (global_dof_index i = 0; i < n_fe_; ++i) {
    const int p = piece_of_dof[i];
    const auto& g = centre[static_cast<std::size_t>(p)];
    const double d[3] = {support_[i][0] - g.x(), support_[i][1] - g.y(), support_[i][2] - g.z()};
    const int k = static_cast<int>(component_[i]), row = reduced_[i];
    rigid(row, 6 * p + k) = 1.0;
    // θ_a × d: about X (0, −d_z, d_y), about Y (d_z, 0, −d_x), about Z (−d_y, d_x, 0)
    const double rot[3][3] = {{0.0, -d[2], d[1]}, {d[2], 0.0, -d[0]}, {-d[1], d[0], 0.0}};
    for (int a = 0; a < 3; ++a) rigid(row, 6 * p + 3 + a) = rot[a][k];
  }
  const Eigen::MatrixXd gram = rigid.transpose() * mass_times(rigid);
  const Eigen::MatrixXd l = gram.llt().matrixL();
  rigid = l.triangularView<Eigen::Lower>().solve(rigid.transpose()).transpose();  // R L⁻ᵀ
}

/// The rigid-body modes to deflate (free elastic bodies only: `rigid` M-orthonormal, m_rigid =
/// M rigid; empty otherwise) and the modes to iterate for, nev_; returns the basis size.
int ModalSolver::plan_iteration(Eigen::MatrixXd& rigid, Eigen::MatrixXd& m_rigid) {
  const bool deflate = options_.deflate_rigid_bodies && problem_.references.empty() && !problem_.clamped && n_extra_ == 0 &&
                       s_.n_constrained == 0;
  if (deflate) {
    make_rigid_deflation(rigid);
    m_rigid = mass_times(rigid);
    s_.rigid_deflated = true;
    s_.rigid_residual = stiffness_times(rigid).norm() / (k_norm_ * rigid.norm());
  }
  const int n_deflated = static_cast<int>(rigid.cols());
  const int margin = std::max(4, options_.modes / 5);
  const int expected_rigid = std::max(problem_.expected_rigid, 0);
  nev_ = std::min((deflate ? 0 : expected_rigid) + options_.modes + margin, n_ - 2 - n_deflated);
  const int ncv = std::min(n_ - 1 - n_deflated, std::max(2 * nev_ + 1, nev_ + 20));
  nev_ = std::min(nev_, ncv - 1);
  s_.n_requested = nev_;
  s_.n_asked = options_.modes;
  return ncv;
}

/// The deflated rigid-body modes (λ = 0) go before the iterated ones.
void ModalSolver::prepend_rigid(const Eigen::MatrixXd& rigid) {
  const auto n_deflated = rigid.cols();
  if (n_deflated == 0) return;
  Eigen::VectorXd all_lambda(n_deflated + lambda_.size());
  all_lambda << Eigen::VectorXd::Zero(n_deflated), lambda_;
  Eigen::MatrixXd all_phi(n_, n_deflated + phi_.cols());
  all_phi << rigid, phi_;
  lambda_ = all_lambda;
  phi_ = all_phi;
  nev_ += static_cast<int>(n_deflated);
}

void ModalSolver::not_factored(const std::string& why) {
  s_.message = "K - sigma M (sigma = " + io::format_number(s_.shift) + " rad^2/s^2) could not be factored" +
               (why.empty() ? std::string() : " (" + why + ")") +
               ": it is not positive definite (a negative stiffness, or a shift so "
               "close to the rigid-body eigenvalue 0 that K - sigma M is singular to working precision; the default "
               "shift here is " + io::format("%.4g", default_shift()) + " rad^2/s^2)";
  stages_.done("factorization", "failed");
}

/// CHOLMOD factor of K − σM (one process), then the block or single-vector Lanczos (iterate()).
bool ModalSolver::solve_cholmod() {
  CholmodFactor factor;
  {
    SpMat shifted = K_ - s_.shift * M_;
    factor.compute(shifted);
  }
  if (factor.info() != Eigen::Success) {
    not_factored("");
    return false;
  }
  s_.factor_entries = factor.stored_entries();
  stages_.done("factorization", "CHOLMOD supernodal LLT of K - sigma M, sigma = " + io::format_number(s_.shift) + ", " +
                                    io::format("%.4g", s_.factor_entries) + " entries in the factor");
  if (options_.condense) {
    condense(factor);
    calibrate(factor);
  }
  Eigen::MatrixXd rigid, m_rigid;
  const int ncv = plan_iteration(rigid, m_rigid);
  return iterate(factor, "CHOLMOD supernodal Cholesky", rigid, m_rigid, ncv);
}

/// MUMPS's Cholesky factor of K − σM through PETSc, on every rank of an MPI run, then SLEPc's
/// Krylov–Schur (`--eigensolver slepc`) or the block or single-vector Lanczos of one process
/// (iterate()), whose solves MUMPS then shares out over the ranks. The same pencil, shift,
/// deflation and tolerance as on CHOLMOD's factor; the bounds use the same factor.
bool ModalSolver::solve_mumps() {
  s_.ranks = mpi_ranks();
  struct Release {  // the ranks' K and M go when the solve ends, before the fit
    ModalSolver& solver;
    ~Release() {
      solver.ranks_.reset();
    }
  } release{*this};
  try {
    Eigen::MatrixXd rigid, m_rigid;
    const int ncv = plan_iteration(rigid, m_rigid);
    // block, lanczos: their basis is on rank 0 and orthogonalized in M there
    if (ranks_ && eigensolver_ != SolveOptions::Eigensolver::slepc) M_ = ranks_->gather(1);
    std::unique_ptr<SlepcShiftInvert> one_process;
    if (!ranks_) one_process = std::make_unique<SlepcShiftInvert>(K_, M_, s_.shift);
    SlepcShiftInvert& slepc = ranks_ ? *ranks_ : *one_process;
    std::string why;
    bool indefinite = true;
    if (!slepc.factor(why, indefinite)) {
      if (indefinite) {
        not_factored(why);
      } else {
        s_.message = "K - sigma M could not be factored: " + why;
        stages_.done("factorization", "failed");
      }
      return false;
    }
    s_.factor_entries = slepc.factor_entries();
    stages_.done("factorization", SlepcShiftInvert::factor_description() + " of K - sigma M, sigma = " + io::format_number(s_.shift) +
                                      ", " + io::format("%.4g", s_.factor_entries) + " entries in the factor");
    if (options_.condense) {
      condense(slepc);
      calibrate(slepc);
    }
    if (eigensolver_ != SolveOptions::Eigensolver::slepc)
      return iterate(slepc, SlepcShiftInvert::factor_description(), rigid, m_rigid, ncv);
    s_.solver = SlepcShiftInvert::description();
    SlepcResult r = slepc.eigenpairs(nev_, ncv, kLanczosTolerance, rigid.cols() > 0 ? &rigid : nullptr);
    s_.n_converged = std::min(r.n_converged, nev_);
    s_.n_operator_applications = r.n_solves;
    if (!r.converged) {
      s_.message = "SLEPc's Krylov-Schur converged " + std::to_string(r.n_converged) + " of " + std::to_string(nev_) +
                   " modes in " + std::to_string(r.n_restarts) + " restarts (" + r.reason + ")";
      stages_.done("lanczos", "failed");
      return false;
    }
    lambda_ = r.lambda;
    phi_ = std::move(r.vectors);  // M-normalized, in a product of the PETSc copy of M
    prepend_rigid(rigid);
    stages_.done("lanczos", std::to_string(nev_) + " modes, SLEPc Krylov-Schur: " + std::to_string(r.n_solves) + " solves, " +
                                std::to_string(r.n_restarts) + " restarts");
    bound_errors(slepc);
  } catch (const std::runtime_error& e) {  // a PETSc, MUMPS or SLEPc call failed: a status, as the others
    s_.message = std::string("the PETSc solve failed: ") + e.what();
    stages_.done("lanczos", "failed");
    return false;
  }
  return true;
}

/// K x: rank 0's K on one process, the ranks' rows under mpirun.
Eigen::MatrixXd ModalSolver::stiffness_times(const Eigen::MatrixXd& x) const {
  if (ranks_) return ranks_->stiffness_times(x);
  return K_ * x;
}

/// M x, the same way.
Eigen::MatrixXd ModalSolver::mass_times(const Eigen::MatrixXd& x) const {
  if (ranks_) return ranks_->mass_times(x);
  return M_ * x;
}

/// The thick-restart block Lanczos (`--eigensolver block`) or Spectra's shift-invert Lanczos on
/// (K − σM)⁻¹M with `factor`; free elastic bodies have their rigid-body modes (`rigid`, from
/// plan_iteration()) deflated from the operator and reported exactly. Then the bounds.
template <typename Factor>
bool ModalSolver::iterate(const Factor& factor, const std::string& factor_name, const Eigen::MatrixXd& rigid,
                          const Eigen::MatrixXd& m_rigid, int ncv) {
  const bool deflate = rigid.cols() > 0;
  std::string detail;
  const auto spectra = [&]() {
    s_.solver = "Spectra 1.0.1 shift-invert Lanczos + " + factor_name;
    ShiftInvert<Factor> op(factor, n_, stages_);
    if (deflate) op.deflate(&rigid, &m_rigid);
    Spectra::SparseSymMatProd<double> mass_op(M_);
    Spectra::SymGEigsShiftSolver<ShiftInvert<Factor>, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert> eigs(
        op, mass_op, nev_, ncv, s_.shift);
    eigs.init();
    s_.n_converged =
        static_cast<int>(eigs.compute(Spectra::SortRule::LargestMagn, 1000, kLanczosTolerance, Spectra::SortRule::SmallestAlge));
    s_.n_operator_applications += op.count();
    if (eigs.info() != Spectra::CompInfo::Successful || s_.n_converged < nev_) {
      s_.message = "the Lanczos iteration converged " + std::to_string(s_.n_converged) + " of " + std::to_string(nev_) +
                   " modes in " + std::to_string(eigs.num_iterations()) + " restarts";
      return false;
    }
    lambda_ = eigs.eigenvalues();
    phi_ = eigs.eigenvectors();
    detail += std::to_string(op.count()) + " solves, " + std::to_string(eigs.num_iterations()) + " restarts";
    return true;
  };
  bool solved = false;
  if (eigensolver_ == SolveOptions::Eigensolver::block) {
    s_.solver = "thick-restart block Lanczos (" + std::to_string(options_.block_size) + " right-hand sides per solve) + " + factor_name;
    BlockLanczosOptions bo;
    bo.nev = nev_;
    bo.block = options_.block_size;
    // A basis of about 3 nev: on n = 2 (41 modes, 170k coordinates, 8 per block) 91 vectors
    // restarted 4 times, 130 once and 4.9 s against 5.4 s (docs/benchmarks.md).
    bo.max_basis = std::max(ncv + options_.block_size, 3 * nev_ + options_.block_size);
    bo.tolerance = kLanczosTolerance;
    int said = 0;
    bo.progress = [&](int solves) {
      if (solves >= said + 50) stages_.say("block lanczos: " + std::to_string(said = solves) + " solves");
    };
    const auto solve = [&](const Eigen::MatrixXd& b) -> Eigen::MatrixXd { return factor.solve(b); };
    BlockLanczosResult r = block_lanczos(solve, M_, s_.shift, bo, deflate ? &rigid : nullptr, deflate ? &m_rigid : nullptr);
    s_.n_converged = r.n_converged;
    s_.n_operator_applications = r.n_solves;
    detail = std::to_string(r.n_solves) + " solves in " + std::to_string(r.n_block_solves) + " blocks, " + std::to_string(r.n_restarts) + " restarts";
    // The block basis rounds at u θ_max (see block_lanczos): when the wanted θ = 1/(λ − σ) span
    // more than 1e8, as with a shift next to the rigid-body modes, the lowest modes keep too few
    // digits there, and Spectra's single-vector Lanczos solves it again.
    const double spread = r.lambda.size() > 0 ? (r.lambda.maxCoeff() - s_.shift) / (r.lambda.minCoeff() - s_.shift) : 0.0;
    if (r.converged && spread <= 1e8) {
      lambda_ = r.lambda;
      phi_ = std::move(r.vectors);
      solved = true;
    } else {
      detail += (r.converged ? ", eigenvalues 1/(lambda - sigma) spread " + io::format("%.2g", spread) : std::string(", not converged")) +
                "; then ";
      solved = spectra();
      if (solved) s_.solver += " (after the block Lanczos: " + std::string(r.converged ? "spread of 1/(lambda - sigma) above 1e8" : "not converged") + ")";
    }
  } else {
    solved = spectra();
  }
  if (!solved) {
    stages_.done("lanczos", "failed");
    return false;
  }
  prepend_rigid(rigid);
  stages_.done("lanczos", std::to_string(nev_) + " modes, " + detail);
  bound_errors(factor);
  return true;
}

/// A bound on each computed eigenvalue's distance to an eigenvalue of the exact pencil (K, M)
/// of the solved coordinates, from its residual in the norm of A⁻¹ = (K − σM)⁻¹ (one block solve
/// on the factor the solve already has). T = A⁻¹M is self-adjoint in the A inner product with
/// eigenvalues μ = 1/(λ − σ); for x with Rayleigh quotient ρ, ν = ρ − σ and r = Kx − ρMx,
/// ‖Tx − x/ν‖_A / ‖x‖_A = ε = ‖r‖_{A⁻¹} / (ν ‖x‖_A), so some μ_i lies within ε of 1/ν (linear
/// bound) and, when the other eigenvalues are at least δ away, within ε²/δ (Kato–Temple; δ from
/// the computed neighbours less their own linear bounds: it assumes no eigenvalue between them was
/// missed, which the dense reference of the stability suite checks). Mapped back to λ through
/// ν = 1/μ; the value reported is ρ, rounded to double. ρ and r are computed in long double: in double, the low modes of a
/// stiff solid cancel in Kx and the rounding of ρ, not the solve, would set the floor. What is
/// left of that rounding is added, u_ld √(row non-zeros) (|x|ᵀ|K||x| + |ρ| |x|ᵀ|M||x|) / xᵀMx
/// (the probabilistic bound of Higham & Mary 2019).
template <typename Factor>
void ModalSolver::bound_errors(const Factor& factor) {
  const int n_modes = static_cast<int>(lambda_.size());
  ResidualSums sums;
  bool summed = false;
  if constexpr (std::is_same_v<Factor, SlepcShiftInvert>) {
    if (mpi_ranks() > 1) {  // each rank over its rows of the PETSc copies of K and M
      sums = factor.residual_sums(phi_);
      summed = true;
    }
  }
  if (!summed) {
    // K and M are symmetric bit for bit (row_assembly.cpp), so row k is column k
    const auto row = [&](int a, Eigen::Index k, const auto& visit) {
      for (SpMat::InnerIterator it(a == 0 ? K_ : M_, k); it; ++it) visit(it.row(), it.value());
    };
    const auto on_threads = [](int groups, const auto& body) {
      dealii::parallel::apply_to_subranges(0, groups, [&](int first, int last) { for (int g = first; g < last; ++g) body(g); }, 1);
    };
    const auto here = [](long double*, int) {};
    const auto solve = [&](const Eigen::MatrixXd& r) -> Eigen::MatrixXd { return factor.solve(r); };
    sums = residual_sums(phi_, 0, n_, row, on_threads, here, solve);
  }
  const Eigen::VectorXd& rho = sums.rho;
  const double u = static_cast<double>(std::numeric_limits<long double>::epsilon()) / 2.0;
  Eigen::VectorXd mu(n_modes), eps(n_modes);
  for (int j = 0; j < n_modes; ++j) {
    const double nu = rho(j) - s_.shift;  // > 0: A is positive definite
    mu(j) = 1.0 / nu;
    eps(j) = std::sqrt(std::max(sums.r_z(j), 0.0)) / (nu * std::sqrt(std::max(nu * sums.x_m_x(j), 1e-300)));
  }
  bound_.resize(n_modes);
  const auto to_lambda = [&](int j, double d_mu) {  // |Δν| for |Δμ| ≤ d_mu
    return d_mu < mu(j) ? d_mu / (mu(j) * (mu(j) - d_mu)) : std::numeric_limits<double>::infinity();
  };
  for (int j = 0; j < n_modes; ++j) {
    double gap = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n_modes; ++k)
      if (k != j) gap = std::min(gap, std::abs(mu(k) - mu(j)) - eps(k));
    // the top computed mode has uncomputed eigenvalues just above it: no gap known there
    if (j == n_modes - 1 && n_modes < n_) gap = 0.0;
    double d_mu = eps(j);
    if (gap > eps(j)) d_mu = std::min(d_mu, eps(j) * eps(j) / gap);
    // the rounding of the long-double sums, and of ρ to the double it is reported in
    const double rounding = u * std::sqrt(sums.row_nnz) * (sums.abs_k(j) + std::abs(rho(j)) * sums.abs_m(j)) / sums.x_m_x(j);
    bound_(j) = to_lambda(j, d_mu) + rounding + std::numeric_limits<double>::epsilon() * std::abs(rho(j));
  }
  // Report the Rayleigh quotients: their error is quadratic in the vector's, where the Ritz
  // values' follows the Lanczos tolerance (1e-12…1e-11 relative on the examples).
  Eigen::PermutationMatrix<Eigen::Dynamic> by_rho(n_modes);  // column j of the sorted set is column order(j)
  Eigen::VectorXi& order = by_rho.indices();
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rho(a) < rho(b); });
  // Permuted in place; the residual norms and Φᵀ M Φ go on to check_accuracy() in the same
  // order, so that it needs no second pass over K and M.
  const Eigen::VectorXd lambda = lambda_;
  phi_ = phi_ * by_rho;
  bound_ = by_rho.transpose() * bound_;
  phi_m_phi_ = by_rho.transpose() * sums.phi_m_phi * by_rho;
  residual_norm_.resize(n_modes);
  for (int j = 0; j < n_modes; ++j) {
    const int from = order(j);
    const bool rigid = lambda(from) == 0.0;  // a deflated rigid-body mode stays exactly 0
    lambda_(j) = rigid ? 0.0 : rho(from);
    residual_norm_(j) = std::sqrt(rigid ? sums.k_k(from) : sums.r_r(from));  // K φ − λ M φ with that λ
  }
}

/// The modes reported: the rigid ones, `modes` flexible ones, and the rest of a cluster.
void ModalSolver::select_modes() {
  // Rigid-body modes: |λ| below 1e-4 of the lowest flexible eigenvalue the problem expects (its
  // lumped model's), else below 1e-3 |σ|. Not |σ| alone: a far shift then counts flexible modes
  // as rigid, and one near 0 counts the rounding-level eigenvalues of the rigid modes (1e-5
  // rad²/s² at σ = −1e-2 in a Debug build) as flexible.
  const double rigid_tolerance = problem_.frequency_estimate_hz > 0.0 ? 1e-4 * std::pow(2.0 * M_PI * problem_.frequency_estimate_hz, 2)
                                                                       : 1e-3 * std::abs(s_.shift);
  int n_rigid = 0;
  while (n_rigid < nev_ && std::abs(lambda_(n_rigid)) <= rigid_tolerance) ++n_rigid;
  s_.n_rigid = n_rigid;
  int count = std::min(nev_, n_rigid + options_.modes);
  while (count > n_rigid && count < nev_ && std::sqrt(lambda_(count)) < std::sqrt(lambda_(count - 1)) * (1.0 + kClusterGap)) ++count;
  if (count == nev_ && nev_ < n_ - 2)
    warnings_.push_back("a cluster of close modes may continue past the " + std::to_string(nev_) + " computed: ask for more modes");
  if (n_rigid + options_.modes > nev_ && nev_ < n_)
    warnings_.push_back("only " + std::to_string(nev_ - n_rigid) + " flexible modes converged below the computed band");
  if (problem_.expected_rigid >= 0 && n_rigid != problem_.expected_rigid)
    warnings_.push_back(std::to_string(n_rigid) + " rigid-body modes where the structure has " +
                        std::to_string(problem_.expected_rigid));
  // A shift far below the band crowds the shifted eigenvalues 1/(λ − σ) together (a relative
  // spread of λ_top / (λ_top − σ)), and Lanczos can then miss modes without a sign.
  const double top = lambda_(std::max(count - 1, 0));
  if (count > n_rigid && -s_.shift > 10.0 * top)
    warnings_.push_back("the shift sigma = " + io::format_number(s_.shift) + " rad^2/s^2 lies more than 10 times below the highest mode " +
                        "found (" + io::format("%.4g", top) + " rad^2/s^2): the shifted eigenvalues crowd together and modes may be " +
                        "missed; use the default shift (" + io::format("%.4g", default_shift()) + " rad^2/s^2) or one near the band");
  lambda_.conservativeResize(count);
  bound_.conservativeResize(count);
  phi_.conservativeResize(Eigen::NoChange, count);
  count_ = count;
  s_.eigenvalues = lambda_;
  if (options_.keep_matrices) s_.vectors = phi_;
  s_.frequencies_hz.resize(count);
  for (int j = 0; j < count; ++j) s_.frequencies_hz(j) = j < n_rigid ? 0.0 : std::sqrt(std::max(lambda_(j), 0.0)) / (2.0 * M_PI);
}

/// Residuals and M-orthogonality against the options' tolerances.
void ModalSolver::check_accuracy() {
  const double k_norm = k_norm_, m_norm = m_norm_;
  // |K φ − λ M φ| and Φᵀ M Φ from bound_errors() (its products in long double)
  s_.residuals.resize(count_);
  for (int j = 0; j < count_; ++j) {
    const double eta = residual_norm_(j) / ((k_norm + std::abs(lambda_(j)) * m_norm) * phi_.col(j).norm());
    s_.residuals(j) = eta;
    s_.max_residual = std::max(s_.max_residual, eta);
  }
  // Claimed digits of each flexible frequency: f ∝ √λ halves the relative error of λ.
  s_.eigenvalue_bounds = bound_;
  s_.digits = Eigen::VectorXd::Zero(count_);
  s_.min_digits = 16.0;
  for (int j = s_.n_rigid; j < count_; ++j) {
    const double lambda = std::max(lambda_(j), std::numeric_limits<double>::min());
    // plus the rounding of f = √λ / 2π itself (2 u)
    s_.digits(j) = std::clamp(-std::log10(0.5 * bound_(j) / lambda + 2.0 * std::numeric_limits<double>::epsilon()), 0.0, 15.9);
    s_.min_digits = std::min(s_.min_digits, s_.digits(j));
  }
  if (std::string w = digits_warning(s_, count_, options_.min_digits); !w.empty()) warnings_.push_back(std::move(w));
  s_.orthogonality = (phi_m_phi_.topLeftCorner(count_, count_) - Eigen::MatrixXd::Identity(count_, count_)).cwiseAbs().maxCoeff();
  if (s_.max_residual > options_.residual_tolerance)
    warnings_.push_back("max relative residual " + io::format_number(s_.max_residual) + " above " +
                        io::format_number(options_.residual_tolerance));
  if (s_.orthogonality > options_.orthogonality_tolerance)
    warnings_.push_back("M-orthogonality error " + io::format_number(s_.orthogonality) + " above " +
                        io::format_number(options_.orthogonality_tolerance));
  if (s_.rigid_deflated && s_.rigid_residual > options_.rigid_residual_tolerance)
    warnings_.push_back("the deflated rigid-body modes leave K R = " + io::format_number(s_.rigid_residual) +
                        " (relative): the mesh is not a set of free bodies");
}

/// Full fields (constraints.distribute) with a fixed sign: the largest displacement component
/// of each mode is positive.
void ModalSolver::reconstruct_fields() {
  using namespace dealii;
  fields_->modes.resize(static_cast<std::size_t>(count_));
  extra_values_.resize(n_extra_, count_);
  for (int j = 0; j < count_; ++j) {
    Vector<double> full(n_total_);
    for (global_dof_index i = 0; i < n_total_; ++i)
      if (reduced_[i] >= 0) full[i] = phi_(reduced_[i], j);
    constraints_.distribute(full);
    double largest = 0.0;
    for (global_dof_index i = 0; i < n_fe_; ++i)
      if (std::abs(full[i]) > std::abs(largest)) largest = full[i];
    if (largest < 0.0) full *= -1.0;
    Vector<double>& fe_part = fields_->modes[static_cast<std::size_t>(j)];
    fe_part.reinit(n_fe_);
    for (global_dof_index i = 0; i < n_fe_; ++i) fe_part[i] = full[i];
    for (int a = 0; a < n_extra_; ++a) extra_values_(a, j) = full[n_fe_ + a];
  }
  fields_->frequencies_hz = s_.frequencies_hz;
  const auto fitted = problem_.extra.size() - 6 * problem_.mesh_nodes.size();
  s_.coordinates.assign(problem_.extra.begin(), problem_.extra.begin() + static_cast<std::ptrdiff_t>(fitted));
  s_.fitted = extra_values_.topRows(static_cast<Eigen::Index>(fitted));
}

/// One pass over the cells: each group's kinetic energy ∫ρ|u|² per mode, and for the bodies
/// with a reference node the mass-weighted least-squares rigid motion about their centre.
void ModalSolver::fit_rigid_motions() {
  using namespace dealii;
  const auto& fe = fields_->fe;
  const QGaussSimplex<3> quadrature = fields_->quadrature();
  const unsigned dofs = fe.n_dofs_per_cell();
  const int n_groups = static_cast<int>(mesh_.groups.size());
  std::vector<int> reference_of_group(static_cast<std::size_t>(n_groups), -1);
  for (std::size_t r = 0; r < problem_.references.size(); ++r)
    reference_of_group[static_cast<std::size_t>(problem_.references[r].group)] = static_cast<int>(r);
  const std::size_t n_ref = problem_.references.size();
  // The sums of one run of cells.
  struct Sums {
    std::vector<Eigen::Matrix<double, 6, 6>> a;
    std::vector<Eigen::MatrixXd> b;
    Eigen::MatrixXd energy;
  };
  std::vector<DoFHandler<3>::active_cell_iterator> cells;
  cells.reserve(fields_->dof_handler.get_triangulation().n_active_cells());
  for (const auto& cell : fields_->dof_handler.active_cell_iterators()) cells.push_back(cell);
  const auto sum_cells = [&](std::size_t begin, std::size_t end) {
    Sums out{std::vector<Eigen::Matrix<double, 6, 6>>(n_ref, Eigen::Matrix<double, 6, 6>::Zero()),
             std::vector<Eigen::MatrixXd>(n_ref, Eigen::MatrixXd::Zero(6, count_)), Eigen::MatrixXd::Zero(n_groups, count_)};
    FEValues<3> values(fields_->mapping(), fe, quadrature, update_values | update_quadrature_points | update_JxW_values);
    // Each shape function has one component, so u(x_q) = Σ_i N_i(x_q) u_i e_comp(i) is summed
    // row by row (no 3 × dofs shape matrix and no general product per point).
    using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMatrix u_cell(dofs, count_), u_q(3, count_);
    Eigen::MatrixXd p_cell(6, dofs);
    std::vector<global_dof_index> local(dofs);
    for (std::size_t c = begin; c < end; ++c) {
      const auto& cell = cells[c];
      const int group = static_cast<int>(cell->material_id());
      const int r = reference_of_group[static_cast<std::size_t>(group)];
      const double rho = problem_.materials[static_cast<std::size_t>(group)].density;
      values.reinit(cell);
      cell->get_dof_indices(local);
      for (unsigned i = 0; i < dofs; ++i)
        for (int j = 0; j < count_; ++j) u_cell(i, j) = fields_->modes[static_cast<std::size_t>(j)][local[i]];
      p_cell.setZero();
      for (unsigned q = 0; q < quadrature.size(); ++q) {
        const double w = rho * values.JxW(q);
        u_q.setZero();
        for (unsigned i = 0; i < dofs; ++i) u_q.row(local_component_[i]) += values.shape_value(i, q) * u_cell.row(i);
        out.energy.row(group) += w * u_q.colwise().squaredNorm();
        if (r < 0) continue;
        const Point<3>& x = values.quadrature_point(q);
        const ReferenceNode& ref = problem_.references[static_cast<std::size_t>(r)];
        const Eigen::Vector3d d(x[0] - ref.centre.x(), x[1] - ref.centre.y(), x[2] - ref.centre.z());
        const Eigen::Matrix<double, 3, 6> g = rigid_motion(d);
        out.a[static_cast<std::size_t>(r)].noalias() += w * g.transpose() * g;
        for (unsigned i = 0; i < dofs; ++i) p_cell.col(i) += (w * values.shape_value(i, q)) * g.row(local_component_[i]).transpose();
      }
      if (r >= 0) out.b[static_cast<std::size_t>(r)].noalias() += p_cell * u_cell;
    }
    return out;
  };
  // Two fixed halves, summed in order: the same sums on every run and any number of cores.
  const std::size_t half = cells.size() / 2;
  auto second = std::async(std::launch::async, sum_cells, half, cells.size());
  Sums sums = sum_cells(0, half);
  const Sums rest = second.get();
  for (std::size_t r = 0; r < n_ref; ++r) sums.a[r] += rest.a[r], sums.b[r] += rest.b[r];
  sums.energy += rest.energy;
  const std::vector<Eigen::Matrix<double, 6, 6>>& a = sums.a;
  const std::vector<Eigen::MatrixXd>& b = sums.b;
  const Eigen::MatrixXd& energy = sums.energy;
  s_.group_energy = energy;
  for (const ReferenceNode& ref : problem_.references) s_.reference_group.push_back(ref.group);
  s_.body_rigidity = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_ref), count_);
  for (std::size_t r = 0; r < n_ref; ++r) {
    const Eigen::MatrixXd x = a[r].ldlt().solve(b[r]);
    s_.fitted.middleRows(problem_.references[r].offset, 6) = x;
    // The share of the body's kinetic energy that its fitted rigid motion carries.
    const int group = problem_.references[r].group;
    for (int j = 0; j < count_; ++j) {
      const double body = energy(group, j);
      s_.body_rigidity(static_cast<Eigen::Index>(r), j) = body > 0.0 ? (x.col(j).transpose() * a[r] * x.col(j))(0, 0) / body : 1.0;
    }
  }
  // Shares of the total kinetic energy (φᵀMφ = 1 includes the engine and load inertias).
  for (int j = 0; j < count_; ++j) {
    double total = energy.col(j).sum();
    for (int e = 0; e < n_extra_; ++e) total += problem_.extra_mass(e) * extra_values_(e, j) * extra_values_(e, j);
    if (total > 0.0) s_.group_energy.col(j) /= total;
  }
}

void ModalSolver::finish() {
  s_.fields = fields_;
  s_.warnings = warnings_;
  if (warnings_.empty()) {
    s_.status = Status::success;
  } else {
    s_.status = Status::inaccurate;
    for (const auto& w : warnings_) s_.message += (s_.message.empty() ? "" : "; ") + w;
  }
}

}  // namespace

void SolveOptions::validate() const {
  io::require(modes >= 1, "SolveOptions", "modes", std::to_string(modes), "must be >= 1");
  io::require(shift <= 0.0 && std::isfinite(shift), "SolveOptions", "shift", io::format_number(shift),
              "must be < 0 rad^2/s^2 (or 0: chosen from the frequency estimate)");
  io::require(residual_tolerance > 0.0, "SolveOptions", "residual_tolerance", io::format_number(residual_tolerance), "must be > 0");
  io::require(orthogonality_tolerance > 0.0, "SolveOptions", "orthogonality_tolerance",
              io::format_number(orthogonality_tolerance), "must be > 0");
  io::require(rigid_residual_tolerance > 0.0, "SolveOptions", "rigid_residual_tolerance",
              io::format_number(rigid_residual_tolerance), "must be > 0");
  io::require(min_digits >= 0.0 && min_digits <= 16.0, "SolveOptions", "min_digits", io::format_number(min_digits),
              "must lie in [0, 16]");
  io::require(block_size >= 1 && block_size <= 64, "SolveOptions", "block_size", std::to_string(block_size), "must lie in 1...64");
}

SolveOptions::Eigensolver eigensolver_from_name(const std::string& name, const std::string& key) {
  const auto& names = eigensolver_names();
  const auto at = std::find(names.begin(), names.end(), name);
  if (at == names.end()) {
    std::string list;  // "block, lanczos or slepc"
    for (std::size_t k = 0; k < names.size(); ++k) list += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
    throw io::InputError(key + " " + name + ": must be " + list, key);
  }
  return static_cast<SolveOptions::Eigensolver>(at - names.begin());
}

void check_problem(const Problem& p) {
  const std::string where = p.mesh.source.empty() ? std::string("FE problem") : p.mesh.source;
  if (p.order != 1 && p.order != 2)
    throw io::InputError(where + ": element order " + std::to_string(p.order) + ": must be 1 or 2", "Problem::order");
  if (p.materials.size() != p.mesh.groups.size())
    throw io::InputError(where + ": " + std::to_string(p.materials.size()) + " materials for " +
                             std::to_string(p.mesh.groups.size()) + " mesh groups: one each",
                         "Problem::materials");
  const auto n_extra = static_cast<Eigen::Index>(p.extra.size());
  if (p.extra_mass.size() != n_extra || p.extra_stiffness.rows() != n_extra || p.extra_stiffness.cols() != n_extra)
    throw io::InputError(where + ": the extra stiffness and mass must be " + std::to_string(n_extra) + " x " +
                             std::to_string(n_extra) + " and " + std::to_string(n_extra),
                         "Problem::extra_stiffness");
  const auto first_mesh_node = n_extra - 6 * static_cast<Eigen::Index>(p.mesh_nodes.size());
  for (const ReferenceNode& r : p.mesh_nodes)
    if (r.offset < first_mesh_node)
      throw io::InputError(where + ": mesh node '" + r.name + "' must have its 6 coordinates among the last " +
                               std::to_string(6 * p.mesh_nodes.size()) + " extra coordinates",
                           "Problem::mesh_nodes");
  std::vector<ReferenceNode> all = p.references;
  all.insert(all.end(), p.mesh_nodes.begin(), p.mesh_nodes.end());
  for (const ReferenceNode& r : all) {
    if (r.group < 0 || r.group >= static_cast<int>(p.mesh.groups.size()))
      throw io::InputError(where + ": reference node '" + r.name + "' names no mesh group", "Problem::references");
    if (r.offset < 0 || r.offset + 6 > n_extra)
      throw io::InputError(where + ": reference node '" + r.name + "' has no 6 extra coordinates at offset " +
                               std::to_string(r.offset),
                           "Problem::references");
  }
}

const char* to_string(Tie tie) {
  switch (tie) {
    case Tie::rim: return "rim";
    case Tie::bore: return "bore";
    case Tie::body: return "body";
    case Tie::hub_zone: return "hub zone";
    case Tie::rim_patch: return "rim patch";
  }
  return "";
}

Solution solve(const Problem& problem, const SolveOptions& options) {
  options.validate();
  check_problem(problem);
  return ModalSolver(problem, options).run();
}

}  // namespace gearvib::fem
