// Assembly and modal solve of the FE model (deal.II + CHOLMOD + Spectra).
#include "gearvib/fem/model.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/work_stream.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include "gearvib/lumped/read_scene.hpp"
#include "mode_fields.hpp"

namespace gearvib::fem {

namespace {

using dealii::types::global_dof_index;
using SpMat = Eigen::SparseMatrix<double>;

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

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

/// y = (K − σM)⁻¹ x with the factor computed once outside (Spectra's shift-invert op).
class CholmodShiftInvert {
 public:
  using Scalar = double;
  CholmodShiftInvert(const Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>& factor, Eigen::Index n,
                     const Stages& stages)
      : factor_(factor), n_(n), stages_(stages) {}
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
  const Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>& factor_;
  Eigen::Index n_;
  const Stages& stages_;
  const Eigen::MatrixXd* r_ = nullptr;
  const Eigen::MatrixXd* m_r_ = nullptr;
  mutable int count_ = 0;
};

/// Up to this many solved coordinates, a dense solve gives every mode (its O(n³) cost: 0.61 s at
/// 884 coordinates on the benchmark machine, where Lanczos took 0.05 s).
constexpr int kDenseLimit = 300;
/// Spectra's convergence test: residual of each Ritz pair below this times its Ritz value.
constexpr double kLanczosTolerance = 1e-10;

double one_norm(const SpMat& a) {
  double best = 0.0;
  for (int k = 0; k < a.outerSize(); ++k) {
    double sum = 0.0;
    for (SpMat::InnerIterator it(a, k); it; ++it) sum += std::abs(it.value());
    best = std::max(best, sum);
  }
  return best;
}

std::string with_commas(long long v) {
  std::string s = std::to_string(v);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

}  // namespace

Solution solve(const Problem& problem, const SolveOptions& options) {
  using namespace dealii;
  Solution s;
  Stages stages(s, options.progress);
  stages.start();
  const MeshData& mesh = problem.mesh;
  s.order = problem.order;
  s.n_cells = mesh.n_cells();
  s.n_nodes = mesh.n_nodes();
  s.expected_rigid = problem.expected_rigid;
  for (const Group& g : mesh.groups) s.group_names.push_back(g.name);
  for (std::size_t g = 0; g < mesh.groups.size(); ++g) {
    s.body_mass.push_back(mass_properties(mesh, static_cast<int>(g), problem.materials[g].density,
                                          Eigen::Vector3d::Zero()).mass);
  }

  auto fields = std::make_shared<ModeFields>(problem.order);
  // ---- the triangulation and the DoFs
  {
    std::vector<Point<3>> vertices;
    vertices.reserve(mesh.nodes.size());
    for (const auto& x : mesh.nodes) vertices.emplace_back(x.x(), x.y(), x.z());
    std::vector<CellData<3>> cells(mesh.cells.size(), CellData<3>(4));
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      for (int k = 0; k < 4; ++k) cells[c].vertices[k] = static_cast<unsigned>(mesh.cells[c][k]);
      cells[c].material_id = static_cast<types::material_id>(mesh.cell_group[c]);
    }
    fields->triangulation.create_triangulation(vertices, cells, SubCellData());
  }
  DoFHandler<3>& dof_handler = fields->dof_handler;
  dof_handler.reinit(fields->triangulation);
  dof_handler.distribute_dofs(fields->fe);
  const auto& fe = fields->fe;
  const MappingFE<3>& mapping = fields->mapping;
  const global_dof_index n_fe = dof_handler.n_dofs();
  const int n_extra = static_cast<int>(problem.extra.size());
  const global_dof_index n_total = n_fe + static_cast<global_dof_index>(n_extra);
  s.n_fe_dofs = static_cast<int>(n_fe);

  std::vector<Point<3>> support(n_fe);
  DoFTools::map_dofs_to_support_points(mapping, dof_handler, support);
  // The displacement component (x, y, z) of each local and each global coordinate.
  std::vector<unsigned> local_component(fe.n_dofs_per_cell());
  for (unsigned k = 0; k < local_component.size(); ++k) local_component[k] = fe.system_to_component_index(k).first;
  std::vector<unsigned> component(n_fe, 0);
  std::vector<global_dof_index> local(fe.n_dofs_per_cell());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(local);
    for (unsigned k = 0; k < local.size(); ++k) component[local[k]] = local_component[k];
  }

  // ---- reference nodes: RBE2 constraint lines u_i = u_R + θ_R × (x_i − c)
  AffineConstraints<double> constraints;
  std::vector<int> owner(n_fe, -1);
  for (std::size_t r = 0; r < problem.references.size(); ++r) {
    const ReferenceNode& ref = problem.references[r];
    const auto radius = [&](const Point<3>& p) {
      return std::hypot(p[1] - ref.centre.y(), p[2] - ref.centre.z());
    };
    std::vector<global_dof_index> coupled;
    if (ref.surface == lumped::CouplingSurface::body) {
      for (const auto& cell : dof_handler.active_cell_iterators())
        if (static_cast<int>(cell->material_id()) == ref.group) {
          cell->get_dof_indices(local);
          coupled.insert(coupled.end(), local.begin(), local.end());
        }
    } else {
      // Faces of the body on its boundary or its interface with another body whose normal is
      // radial about the body's axis (a line along X through its centre).
      struct Face {
        DoFHandler<3>::active_cell_iterator cell;
        unsigned face;
        double r_min, r_max;
      };
      std::vector<Face> faces;
      for (const auto& cell : dof_handler.active_cell_iterators()) {
        if (static_cast<int>(cell->material_id()) != ref.group) continue;
        for (const unsigned f : cell->face_indices()) {
          if (!cell->face(f)->at_boundary() && static_cast<int>(cell->neighbor(f)->material_id()) == ref.group)
            continue;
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
          faces.push_back({cell, f, r_min, r_max});
        }
      }
      double outer = 0.0, inner = 1e300;
      for (const Face& f : faces) outer = std::max(outer, f.r_max), inner = std::min(inner, f.r_min);
      constexpr double kTolerance = 1e-3;  // relative; the nodes of a cylinder lie on it
      if (ref.surface == lumped::CouplingSurface::bore && !(inner < outer * (1.0 - kTolerance)))
        throw io::InputError(mesh.source + ": body '" + mesh.groups[ref.group].name +
                             "' has no bore (its only cylindrical face is its rim): use "
                             "coupling_surface = \"rim\" or \"body\"");
      std::vector<global_dof_index> face_dofs;
      for (const Face& f : faces) {
        const bool take = ref.surface == lumped::CouplingSurface::rim
                              ? f.r_min >= outer * (1.0 - kTolerance)
                              : f.r_max <= inner * (1.0 + kTolerance);
        if (!take) continue;
        face_dofs.resize(fe.n_dofs_per_face(f.face));
        f.cell->face(f.face)->get_dof_indices(face_dofs);
        coupled.insert(coupled.end(), face_dofs.begin(), face_dofs.end());
      }
    }
    std::sort(coupled.begin(), coupled.end());
    coupled.erase(std::unique(coupled.begin(), coupled.end()), coupled.end());
    if (coupled.empty())
      throw io::InputError(mesh.source + ": body '" + mesh.groups[ref.group].name + "' has no " +
                           lumped::to_string(ref.surface) + " face to tie its reference node to");
    const global_dof_index base = n_fe + static_cast<global_dof_index>(ref.offset);
    for (const global_dof_index i : coupled) {
      if (owner[i] >= 0)
        throw io::InputError(mesh.source + ": bodies '" + mesh.groups[problem.references[owner[i]].group].name +
                             "' and '" + mesh.groups[ref.group].name + "' share nodes on their coupling surfaces");
      owner[i] = static_cast<int>(r);
      const double rx = support[i][0] - ref.centre.x(), ry = support[i][1] - ref.centre.y(),
                   rz = support[i][2] - ref.centre.z();
      constraints.add_line(i);
      switch (component[i]) {
        case 0:  // u_x + θ_y r_z − θ_z r_y
          constraints.add_entries(i, {{base + 0, 1.0}, {base + 4, rz}, {base + 5, -ry}});
          break;
        case 1:  // u_y + θ_z r_x − θ_x r_z
          constraints.add_entries(i, {{base + 1, 1.0}, {base + 5, rx}, {base + 3, -rz}});
          break;
        default:  // u_z + θ_x r_y − θ_y r_x
          constraints.add_entries(i, {{base + 2, 1.0}, {base + 3, ry}, {base + 4, -rx}});
      }
    }
  }
  if (problem.clamped)
    for (global_dof_index i = 0; i < n_fe; ++i)
      if (owner[i] < 0 && problem.clamped(Eigen::Vector3d(support[i][0], support[i][1], support[i][2])))
        constraints.add_line(i);
  constraints.close();
  s.n_constrained = static_cast<int>(constraints.n_constraints());

  std::vector<int> reduced(n_total, -1);
  int n = 0;
  for (global_dof_index i = 0; i < n_total; ++i)
    if (!constraints.is_constrained(i)) reduced[i] = n++;
  s.n_dofs = n;
  stages.done("setup", with_commas(static_cast<long long>(n_fe)) + " FE coordinates on " +
                           with_commas(s.n_cells) + " cells (P" + std::to_string(problem.order) + "), " +
                           with_commas(s.n_constrained) + " tied or clamped, " + with_commas(n) + " solved");

  // ---- assembly (deal.II step-8 elasticity, consistent mass)
  SpMat K(n, n), M(n, n);
  {
    DynamicSparsityPattern dsp(n_total);
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      cell->get_dof_indices(local);
      constraints.add_entries_local_to_global(local, dsp, /*keep_constrained_dofs=*/false);
    }
    for (int a = 0; a < n_extra; ++a)
      for (int b = 0; b < n_extra; ++b)
        if (a == b || problem.extra_stiffness(a, b) != 0.0) dsp.add(n_fe + a, n_fe + b);
    SparsityPattern pattern;
    pattern.copy_from(dsp);
    SparseMatrix<double> k_global(pattern), m_global(pattern);

    // Cell matrices on all threads (deal.II WorkStream), summed into K and M by one copier.
    const QGaussSimplex<3> quadrature(problem.order + 1);
    const unsigned dofs = fe.n_dofs_per_cell();
    const std::vector<unsigned>& comp = local_component;
    struct Scratch {
      Scratch(const Mapping<3>& mapping, const FiniteElement<3>& fe, const Quadrature<3>& q)
          : values(mapping, fe, q, update_values | update_gradients | update_JxW_values) {}
      Scratch(const Scratch& other)
          : values(other.values.get_mapping(), other.values.get_fe(), other.values.get_quadrature(),
                   other.values.get_update_flags()) {}
      FEValues<3> values;
    };
    struct Copy {
      FullMatrix<double> k, m;
      std::vector<global_dof_index> dofs;
    };
    const auto worker = [&](const DoFHandler<3>::active_cell_iterator& cell, Scratch& scratch, Copy& copy) {
      const lumped::Material& mat = problem.materials[cell->material_id()];
      const double mu = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio));
      const double lambda = mat.youngs_modulus * mat.poisson_ratio /
                            ((1.0 + mat.poisson_ratio) * (1.0 - 2.0 * mat.poisson_ratio));
      FEValues<3>& values = scratch.values;
      values.reinit(cell);
      copy.k.reinit(dofs, dofs);
      copy.m.reinit(dofs, dofs);
      copy.dofs.resize(dofs);
      for (unsigned q = 0; q < quadrature.size(); ++q) {
        const double jxw = values.JxW(q);
        for (unsigned i = 0; i < dofs; ++i) {
          const Tensor<1, 3> gi = values.shape_grad(i, q);
          const double vi = values.shape_value(i, q);
          for (unsigned j = i; j < dofs; ++j) {
            const Tensor<1, 3> gj = values.shape_grad(j, q);
            double k = gi[comp[i]] * gj[comp[j]] * lambda + gi[comp[j]] * gj[comp[i]] * mu;
            if (comp[i] == comp[j]) {
              k += (gi * gj) * mu;
              copy.m(i, j) += mat.density * vi * values.shape_value(j, q) * jxw;
            }
            copy.k(i, j) += k * jxw;
          }
        }
      }
      for (unsigned i = 0; i < dofs; ++i)
        for (unsigned j = 0; j < i; ++j) copy.k(i, j) = copy.k(j, i), copy.m(i, j) = copy.m(j, i);
      cell->get_dof_indices(copy.dofs);
    };
    const auto copier = [&](const Copy& copy) {
      constraints.distribute_local_to_global(copy.k, copy.dofs, k_global);
      constraints.distribute_local_to_global(copy.m, copy.dofs, m_global);
    };
    WorkStream::run(dof_handler.begin_active(), dof_handler.end(), worker, copier, Scratch(mapping, fe, quadrature), Copy());
    for (int a = 0; a < n_extra; ++a) {
      for (int b = 0; b < n_extra; ++b)
        if (problem.extra_stiffness(a, b) != 0.0) k_global.add(n_fe + a, n_fe + b, problem.extra_stiffness(a, b));
      if (problem.extra_mass(a) != 0.0) m_global.add(n_fe + a, n_fe + a, problem.extra_mass(a));
    }
    // Only unconstrained rows and columns reach the eigensolver (constrained rows keep a
    // diagonal entry in deal.II's matrices that would be a spurious mode).
    std::vector<Eigen::Triplet<double>> kt, mt;
    kt.reserve(pattern.n_nonzero_elements());
    mt.reserve(pattern.n_nonzero_elements());
    for (global_dof_index row = 0; row < n_total; ++row) {
      const int r = reduced[row];
      if (r < 0) continue;
      for (auto it = k_global.begin(row); it != k_global.end(row); ++it) {
        const int c = reduced[it->column()];
        if (c >= 0 && it->value() != 0.0) kt.emplace_back(r, c, it->value());
      }
      for (auto it = m_global.begin(row); it != m_global.end(row); ++it) {
        const int c = reduced[it->column()];
        if (c >= 0 && it->value() != 0.0) mt.emplace_back(r, c, it->value());
      }
    }
    K.setFromTriplets(kt.begin(), kt.end());
    M.setFromTriplets(mt.begin(), mt.end());
  }
  stages.done("assembly", with_commas(K.nonZeros()) + " non-zeros in K");

  // ---- the shift and the factorization
  const double f_estimate = problem.frequency_estimate_hz > 0.0 ? problem.frequency_estimate_hz : 100.0;
  const double omega_estimate = 2.0 * M_PI * f_estimate;
  s.shift = options.shift < 0.0 ? options.shift : -std::pow(0.2 * omega_estimate, 2);
  const int expected_rigid = std::max(problem.expected_rigid, 0);
  const int margin = std::max(4, options.modes / 5);
  Eigen::VectorXd lambda;
  Eigen::MatrixXd phi;
  int nev = 0;
  if (n <= kDenseLimit) {
    // Few coordinates (a mesh coarse or tied nearly whole): all modes by a dense solve.
    s.solver = "Eigen dense generalized symmetric solver (all modes)";
    const Eigen::MatrixXd k_dense = K, m_dense = M;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(k_dense, m_dense);
    if (dense.info() != Eigen::Success) {
      s.message = "the dense eigen-solve failed (M not positive definite?)";
      return s;
    }
    lambda = dense.eigenvalues();
    phi = dense.eigenvectors();
    nev = n;
    s.n_requested = s.n_converged = n;
    stages.done("dense eigen-solve", std::to_string(n) + " modes");
  } else {
    Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> factor;
    {
      SpMat shifted = K - s.shift * M;
      factor.compute(shifted);
    }
    if (factor.info() != Eigen::Success) {
      s.message = "K - sigma M (sigma = " + lumped::format_number(s.shift) +
                  " rad^2/s^2) could not be factored: it is not positive definite (a negative "
                  "stiffness or a mode below the shift)";
      stages.done("factorization", "failed");
      return s;
    }
    stages.done("factorization", "CHOLMOD supernodal LLT of K - sigma M, sigma = " + lumped::format_number(s.shift));

    // Free elastic bodies: their rigid-body modes are known; deflate them from the operator.
    Eigen::MatrixXd rigid, m_rigid;
    const bool deflate = options.deflate_rigid_bodies && problem.references.empty() && !problem.clamped &&
                         n_extra == 0 && s.n_constrained == 0;
    if (deflate) {
      const std::vector<int> piece = piece_of_cell(mesh);
      const int n_pieces = piece.empty() ? 0 : *std::max_element(piece.begin(), piece.end()) + 1;
      std::vector<int> piece_of_dof(n_fe, 0);
      std::vector<Eigen::Vector3d> centre(static_cast<std::size_t>(n_pieces), Eigen::Vector3d::Zero());
      std::vector<int> count_of(static_cast<std::size_t>(n_pieces), 0);
      int c = 0;
      for (const auto& cell : dof_handler.active_cell_iterators()) {
        cell->get_dof_indices(local);
        for (const auto i : local) piece_of_dof[i] = piece[static_cast<std::size_t>(c)];
        ++c;
      }
      for (global_dof_index i = 0; i < n_fe; ++i) {
        const auto p = static_cast<std::size_t>(piece_of_dof[i]);
        centre[p] += Eigen::Vector3d(support[i][0], support[i][1], support[i][2]);
        ++count_of[p];
      }
      for (int p = 0; p < n_pieces; ++p) centre[static_cast<std::size_t>(p)] /= std::max(count_of[static_cast<std::size_t>(p)], 1);
      rigid = Eigen::MatrixXd::Zero(n, 6 * n_pieces);
      for (global_dof_index i = 0; i < n_fe; ++i) {
        const int p = piece_of_dof[i];
        const auto& g = centre[static_cast<std::size_t>(p)];
        const double d[3] = {support[i][0] - g.x(), support[i][1] - g.y(), support[i][2] - g.z()};
        const int k = static_cast<int>(component[i]), row = reduced[i];
        rigid(row, 6 * p + k) = 1.0;
        // θ_a × d: about X (0, −d_z, d_y), about Y (d_z, 0, −d_x), about Z (−d_y, d_x, 0)
        const double rot[3][3] = {{0.0, -d[2], d[1]}, {d[2], 0.0, -d[0]}, {-d[1], d[0], 0.0}};
        for (int a = 0; a < 3; ++a) rigid(row, 6 * p + 3 + a) = rot[a][k];
      }
      const Eigen::MatrixXd gram = rigid.transpose() * (M * rigid);
      const Eigen::MatrixXd l = gram.llt().matrixL();
      rigid = l.triangularView<Eigen::Lower>().solve(rigid.transpose()).transpose();  // R L⁻ᵀ
      m_rigid = M * rigid;
      s.rigid_deflated = true;
      s.rigid_residual = (K * rigid).norm() / (one_norm(K) * rigid.norm());
    }
    const int n_deflated = static_cast<int>(rigid.cols());
    nev = std::min((deflate ? 0 : expected_rigid) + options.modes + margin, n - 2 - n_deflated);
    const int ncv = std::min(n - 1 - n_deflated, std::max(2 * nev + 1, nev + 20));
    nev = std::min(nev, ncv - 1);
    s.n_requested = nev;
    CholmodShiftInvert op(factor, n, stages);
    if (deflate) op.deflate(&rigid, &m_rigid);
    Spectra::SparseSymMatProd<double> mass_op(M);
    Spectra::SymGEigsShiftSolver<CholmodShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
        eigs(op, mass_op, nev, ncv, s.shift);
    eigs.init();
    s.n_converged = static_cast<int>(eigs.compute(Spectra::SortRule::LargestMagn, 1000, kLanczosTolerance, Spectra::SortRule::SmallestAlge));
    s.n_operator_applications = op.count();
    if (eigs.info() != Spectra::CompInfo::Successful || s.n_converged < nev) {
      s.message = "the Lanczos iteration converged " + std::to_string(s.n_converged) + " of " +
                  std::to_string(nev) + " modes in " + std::to_string(eigs.num_iterations()) + " restarts";
      stages.done("lanczos", "failed");
      return s;
    }
    lambda = eigs.eigenvalues();
    phi = eigs.eigenvectors();
    if (n_deflated > 0) {
      Eigen::VectorXd all_lambda(n_deflated + lambda.size());
      all_lambda << Eigen::VectorXd::Zero(n_deflated), lambda;
      Eigen::MatrixXd all_phi(n, n_deflated + phi.cols());
      all_phi << rigid, phi;
      lambda = all_lambda;
      phi = all_phi;
      nev += n_deflated;
    }
    stages.done("lanczos", std::to_string(nev) + " modes, " + std::to_string(op.count()) + " solves, " +
                               std::to_string(eigs.num_iterations()) + " restarts");
  }

  // ---- which modes to report: rigid ones, `modes` flexible ones, and the rest of a cluster
  const double rigid_tolerance = 1e-3 * std::abs(s.shift);
  int n_rigid = 0;
  while (n_rigid < nev && std::abs(lambda(n_rigid)) <= rigid_tolerance) ++n_rigid;
  s.n_rigid = n_rigid;
  int count = std::min(nev, n_rigid + options.modes);
  while (count > n_rigid && count < nev && std::sqrt(lambda(count)) < std::sqrt(lambda(count - 1)) * (1.0 + 1e-3)) ++count;
  std::vector<std::string> warnings;
  if (count == nev && nev < n - 2)
    warnings.push_back("a cluster of close modes may continue past the " + std::to_string(nev) +
                       " computed: ask for more modes");
  if (n_rigid + options.modes > nev && nev < n)
    warnings.push_back("only " + std::to_string(nev - n_rigid) + " flexible modes converged below the computed band");
  if (problem.expected_rigid >= 0 && n_rigid != problem.expected_rigid)
    warnings.push_back(std::to_string(n_rigid) + " rigid-body modes where the structure has " +
                       std::to_string(problem.expected_rigid));
  lambda.conservativeResize(count);
  phi.conservativeResize(Eigen::NoChange, count);

  // ---- residuals and orthogonality
  const double k_norm = one_norm(K), m_norm = one_norm(M);
  for (int j = 0; j < count; ++j) {
    const Eigen::VectorXd r = K * phi.col(j) - lambda(j) * (M * phi.col(j));
    const double eta = r.norm() / ((k_norm + std::abs(lambda(j)) * m_norm) * phi.col(j).norm());
    s.max_residual = std::max(s.max_residual, eta);
  }
  const Eigen::MatrixXd mphi = M * phi;
  s.orthogonality = (phi.transpose() * mphi - Eigen::MatrixXd::Identity(count, count)).cwiseAbs().maxCoeff();
  if (s.max_residual > 1e-8)
    warnings.push_back("max relative residual " + lumped::format_number(s.max_residual) + " above 1e-8");
  if (s.orthogonality > 1e-8)
    warnings.push_back("M-orthogonality error " + lumped::format_number(s.orthogonality) + " above 1e-8");
  if (s.rigid_deflated && s.rigid_residual > 1e-10)
    warnings.push_back("the deflated rigid-body modes leave K R = " + lumped::format_number(s.rigid_residual) +
                       " (relative): the mesh is not a set of free bodies");

  s.eigenvalues = lambda;
  s.frequencies_hz.resize(count);
  for (int j = 0; j < count; ++j)
    s.frequencies_hz(j) = j < n_rigid ? 0.0 : std::sqrt(std::max(lambda(j), 0.0)) / (2.0 * M_PI);

  // ---- full fields (constraints.distribute), a fixed sign, and the fitted body motions
  fields->modes.resize(static_cast<std::size_t>(count));
  Eigen::MatrixXd extra_values(n_extra, count);
  for (int j = 0; j < count; ++j) {
    Vector<double> full(n_total);
    for (global_dof_index i = 0; i < n_total; ++i)
      if (reduced[i] >= 0) full[i] = phi(reduced[i], j);
    constraints.distribute(full);
    // Sign: the largest displacement component of the mode is positive.
    double largest = 0.0;
    for (global_dof_index i = 0; i < n_fe; ++i)
      if (std::abs(full[i]) > std::abs(largest)) largest = full[i];
    if (largest < 0.0) full *= -1.0;
    Vector<double>& fe_part = fields->modes[static_cast<std::size_t>(j)];
    fe_part.reinit(n_fe);
    for (global_dof_index i = 0; i < n_fe; ++i) fe_part[i] = full[i];
    for (int a = 0; a < n_extra; ++a) extra_values(a, j) = full[n_fe + a];
  }
  fields->frequencies_hz = s.frequencies_hz;
  s.coordinates = problem.extra;
  s.fitted = extra_values;
  {
    // One pass over the cells: each group's kinetic energy ∫ρ|u|² per mode, and for the bodies
    // with a reference node the mass-weighted least-squares rigid motion about their centre.
    const QGaussSimplex<3> quadrature(problem.order + 1);
    FEValues<3> values(mapping, fe, quadrature, update_values | update_quadrature_points | update_JxW_values);
    const unsigned dofs = fe.n_dofs_per_cell();
    const int n_groups = static_cast<int>(mesh.groups.size());
    std::vector<int> reference_of_group(static_cast<std::size_t>(n_groups), -1);
    for (std::size_t r = 0; r < problem.references.size(); ++r)
      reference_of_group[static_cast<std::size_t>(problem.references[r].group)] = static_cast<int>(r);
    const std::size_t n_ref = problem.references.size();
    std::vector<Eigen::Matrix<double, 6, 6>> a(n_ref, Eigen::Matrix<double, 6, 6>::Zero());
    std::vector<Eigen::MatrixXd> b(n_ref, Eigen::MatrixXd::Zero(6, count));
    Eigen::MatrixXd energy = Eigen::MatrixXd::Zero(n_groups, count);
    Eigen::MatrixXd p_cell(6, dofs), u_cell(dofs, count), shape(3, dofs);
    const std::vector<unsigned>& comp = local_component;
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      const int group = static_cast<int>(cell->material_id());
      const int r = reference_of_group[static_cast<std::size_t>(group)];
      const double rho = problem.materials[static_cast<std::size_t>(group)].density;
      values.reinit(cell);
      cell->get_dof_indices(local);
      for (unsigned i = 0; i < dofs; ++i)
        for (int j = 0; j < count; ++j) u_cell(i, j) = fields->modes[static_cast<std::size_t>(j)][local[i]];
      p_cell.setZero();
      for (unsigned q = 0; q < quadrature.size(); ++q) {
        const double w = rho * values.JxW(q);
        shape.setZero();
        for (unsigned i = 0; i < dofs; ++i) shape(comp[i], i) = values.shape_value(i, q);
        energy.row(group) += w * (shape * u_cell).colwise().squaredNorm();
        if (r < 0) continue;
        const Point<3>& x = values.quadrature_point(q);
        const ReferenceNode& ref = problem.references[static_cast<std::size_t>(r)];
        const Eigen::Vector3d d(x[0] - ref.centre.x(), x[1] - ref.centre.y(), x[2] - ref.centre.z());
        // Rigid motion u = a + θ × d = G(d) [a; θ] with G = [I, −[d]×].
        Eigen::Matrix<double, 3, 6> g;
        g << 1, 0, 0, 0, d.z(), -d.y(),
             0, 1, 0, -d.z(), 0, d.x(),
             0, 0, 1, d.y(), -d.x(), 0;
        a[static_cast<std::size_t>(r)].noalias() += w * g.transpose() * g;
        p_cell.noalias() += w * g.transpose() * shape;
      }
      if (r >= 0) b[static_cast<std::size_t>(r)].noalias() += p_cell * u_cell;
    }
    s.group_energy = energy;
    for (const ReferenceNode& ref : problem.references) s.reference_group.push_back(ref.group);
    s.body_rigidity = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_ref), count);
    for (std::size_t r = 0; r < n_ref; ++r) {
      const Eigen::MatrixXd x = a[r].ldlt().solve(b[r]);
      s.fitted.middleRows(problem.references[r].offset, 6) = x;
      // The share of the body's kinetic energy that its fitted rigid motion carries.
      const int group = problem.references[r].group;
      for (int j = 0; j < count; ++j) {
        const double body = energy(group, j);
        s.body_rigidity(static_cast<Eigen::Index>(r), j) = body > 0.0 ? (x.col(j).transpose() * a[r] * x.col(j))(0, 0) / body : 1.0;
      }
    }
    // Shares of the total kinetic energy (φᵀMφ = 1 includes the engine and load inertias).
    for (int j = 0; j < count; ++j) {
      double total = energy.col(j).sum();
      for (int e = 0; e < n_extra; ++e) total += problem.extra_mass(e) * extra_values(e, j) * extra_values(e, j);
      if (total > 0.0) s.group_energy.col(j) /= total;
    }
  }
  stages.done("fit", "rigid-body motion of " + std::to_string(problem.references.size()) + " bodies fitted");

  s.fields = fields;
  if (warnings.empty()) {
    s.status = Status::success;
  } else {
    s.status = Status::inaccurate;
    for (const auto& w : warnings) s.message += (s.message.empty() ? "" : "; ") + w;
  }
  return s;
}

}  // namespace gearvib::fem
