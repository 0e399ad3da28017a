// The modal solve of the FE model as a list of stages over typed state, in the shape of deal.II's
// step-8 and step-36 run(): the coordinates (dof_map), the pencil (pencil), one factor of K − σM
// (shifted_factor), the eigen-solve (eigensolvers), the accuracy bounds (accuracy), the static
// condensation (condensation) and the fitted body motions (body_fit). docs/fem.md describes the
// model and the solver.
#include "gearvib/fem/model.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/mpi.hpp"
#include "accuracy.hpp"
#include "body_fit.hpp"
#include "condensation.hpp"
#include "dof_map.hpp"
#include "eigensolvers.hpp"
#include "discretisation.hpp"
#include "mpi_runtime.hpp"
#include "rank_modes.hpp"
#include "pencil.hpp"
#include "rank_dofs.hpp"
#include "shifted_factor.hpp"
#include "slepc_eigensolver.hpp"
#include "stage_clock.hpp"

namespace gearvib::fem {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

namespace {

/// Up to this many solved coordinates, a dense solve gives every mode (its O(n³) cost: 0.61 s at
/// 884 coordinates on the benchmark machine, where Lanczos took 0.05 s).
constexpr int kDenseLimit = 300;
/// A request for half the modes or more is solved densely up to this many coordinates: Lanczos
/// with a Krylov space the size of the problem loses orthogonality (measured: 3 digits left on
/// 392 coordinates with every mode asked), where the dense solve keeps them all.
constexpr int kDenseAllModesLimit = 4000;
/// Relative gap below which the next mode continues a cluster that the mode count would split.
constexpr double kClusterGap = 1e-3;

}  // namespace

std::optional<SolverWarning> digits_warning(const Solution& s, int used, double floor) {
  const int n = used < 0 ? static_cast<int>(s.digits.size()) : std::min(used, static_cast<int>(s.digits.size()));
  int mode = -1;
  for (int j = s.n_rigid; j < n; ++j)
    if (mode < 0 || s.digits(j) < s.digits(mode)) mode = j;
  if (mode < 0 || !(s.digits(mode) < floor)) return std::nullopt;
  SolverWarning w;
  w.kind = SolverWarning::Kind::frequency_digits;
  w.mode = mode;
  w.value = s.digits(mode);
  w.limit = floor;
  return w;
}

std::string to_string(const SolverWarning& w, const Solution& s) {
  using Kind = SolverWarning::Kind;
  switch (w.kind) {
    case Kind::volumetric_locking:
      return "body '" + s.group_names[static_cast<std::size_t>(w.group)] + "': poisson_ratio = " + io::format_number(w.value) + " on P" +
             std::to_string(s.order) + " tetrahedra: volumetric locking makes the solid too stiff" +
             (s.order == 1 ? " (use [fem] order = 2)" : " (P2 locks too as nu approaches 0.5)");
    case Kind::cluster_continues:
      return "a cluster of close modes may continue past the " + std::to_string(static_cast<int>(w.value)) + " computed: ask for more modes";
    case Kind::few_converged:
      return "only " + std::to_string(static_cast<int>(w.value)) + " flexible modes converged below the computed band";
    case Kind::rigid_count:
      return std::to_string(static_cast<int>(w.value)) + " rigid-body modes where the structure has " + std::to_string(static_cast<int>(w.limit));
    case Kind::far_shift:
      return "the shift sigma = " + io::format_number(w.value) + " rad^2/s^2 lies more than 10 times below the highest mode found (" +
             io::format("%.4g", w.limit) + " rad^2/s^2): the shifted eigenvalues crowd together and modes may be missed; use the "
             "default shift (" + io::format("%.4g", w.suggested) + " rad^2/s^2) or one near the band";
    case Kind::frequency_digits:
      return "frequency digits: mode " + std::to_string(w.mode + 1) + " (" + io::format("%.6g", s.frequencies_hz(w.mode)) +
             " Hz) keeps only " + io::format("%.1f", w.value) + " significant digits (|d lambda| <= " +
             io::format("%.2e", s.eigenvalue_bounds(w.mode)) + " rad^2/s^2), fewer than " + io::format("%.1f", w.limit);
    case Kind::residual:
      return "max relative residual " + io::format_number(w.value) + " above " + io::format_number(w.limit);
    case Kind::orthogonality:
      return "M-orthogonality error " + io::format_number(w.value) + " above " + io::format_number(w.limit);
    case Kind::rigid_residual:
      return "the deflated rigid-body modes leave K R = " + io::format_number(w.value) + " (relative): the mesh is not a set of free bodies";
  }
  return "";
}

namespace {

/// The modal solve in stages (run()), each on the typed state the stages before it made.
class ModalSolver {
 public:
  ModalSolver(const Problem& problem, const SolveOptions& options)
      : problem_(problem),
        options_(options),
        eigensolver_(options.eigensolver.value_or(mpi_ranks() > 1 ? SolveOptions::Eigensolver::slepc : SolveOptions::Eigensolver::block)),
        clock_(s_, options.progress) {}

  Solution run() {
    if (modes_on_ranks()) drop_kept_modes();  // a solve before this one that stopped early
    clock_.start();
    describe_problem();
    // The coordinates: of the whole mesh on one process, of each rank's part under mpirun; the
    // input checks of the coupling geometry, before any assembly.
    std::unique_ptr<const DofMap> whole;
    if (mpi_ranks() > 1)
      RankDofs::distribute(problem_, s_.curved);
    else
      whole = std::make_unique<const DofMap>(problem_, s_.curved);
    whole_ = whole.get();
    const SolvedCoordinates& dofs = whole ? static_cast<const SolvedCoordinates&>(*whole) : *rank_dofs();
    s_.n_fe_dofs = static_cast<int>(dofs.n_fe);
    s_.n_constrained = dofs.n_constrained();
    s_.n_dofs = dofs.n;
    clock_.done("setup", io::with_commas(static_cast<long long>(dofs.n_fe)) + " FE coordinates on " + io::with_commas(s_.n_cells) +
                             " cells (P" + std::to_string(problem_.order) + "), " + io::with_commas(s_.n_constrained) +
                             " tied or clamped, " + io::with_commas(dofs.n) + " solved" +
                             (whole ? "" : ", each rank its part of the mesh"));
    s_.shift = options_.shift < 0.0 ? options_.shift : default_shift();
    const std::unique_ptr<Pencil> assembled = whole ? std::make_unique<Pencil>(problem_, *whole, s_)
                                                    : std::make_unique<Pencil>(problem_, *rank_dofs(), s_.shift, s_);
    Pencil& pencil = *assembled;
    clock_.done("assembly", io::with_commas(pencil.k_entries) + " non-zeros in K" + pencil.detail);
    if (options_.keep_matrices) {
      s_.stiffness = pencil.gather(0);
      s_.mass = pencil.gather(1);
    }
    Accuracy accuracy;
    const auto rigid_motions = [&] { return whole ? whole->free_body_motions() : rank_dofs()->rigid_motions; };
    if (!solve_bound_and_condense(dofs, rigid_motions, pencil, accuracy)) return s_;
    pencil.release();  // the ranks' K and M go before the fit
    select_modes(accuracy, dofs.n);
    check_accuracy(accuracy, pencil, lambda_, phi_, options_, s_, warnings_);
    if (!whole && !modes_on_ranks()) {  // solved on rank 0 (dense, block or single-vector Lanczos): kept on the ranks from here
      keep_on_ranks(phi_, rank_dofs()->firsts);
      phi_.resize(0, phi_.cols());
    }
    orient_modes(dofs);
    const bool pieces = options_.keep_fields && options_.field_pieces && !whole;
    if (options_.keep_fields && !pieces) reconstruct_fields();
    std::unique_ptr<Discretisation> piece;
    fit_rigid_motions(problem_, whole.get(), phi_, extra_values_, s_, pieces ? &piece : nullptr);
    if (pieces) keep_piece(std::move(piece));
    if (modes_on_ranks()) drop_kept_modes();
    clock_.done("fit", "rigid-body motion of " + std::to_string(problem_.references.size()) + " bodies fitted" +
                           (mpi_ranks() > 1 ? " on " + std::to_string(mpi_ranks()) + " MPI ranks" : ""));
    s_.peak_rss_mb_per_rank = gather_peak_rss_mb();
    finish();
    return s_;
  }

 private:
  void describe_problem();
  double default_shift() const;
  using RigidMotions = std::function<Eigen::MatrixXd()>;
  bool solve_bound_and_condense(const SolvedCoordinates& dofs, const RigidMotions& rigid, Pencil& pencil, Accuracy& accuracy);
  std::unique_ptr<ShiftedFactor> eigensolve(const SolvedCoordinates& dofs, const RigidMotions& rigid, Pencil& pencil, bool dense);
  std::unique_ptr<ShiftedFactor> factor_pencil(Pencil& pencil);
  void not_factored(const std::string& why);
  void condense_onto_lumped(const SolvedCoordinates& dofs, const Pencil& pencil, const ShiftedFactor& factor);
  void select_modes(Accuracy& accuracy, int n);
  void orient_modes(const SolvedCoordinates& dofs);
  void reconstruct_fields();
  void keep_piece(std::unique_ptr<Discretisation> piece);
  void finish();

  const Problem& problem_;
  const SolveOptions& options_;
  const SolveOptions::Eigensolver eigensolver_;  ///< options_.eigensolver, or the default of this run
  Solution s_;
  StageClock clock_;
  Eigen::VectorXd lambda_;
  Eigen::MatrixXd phi_;
  int nev_ = 0;                     ///< modes the eigen-solve computed
  std::vector<SolverWarning> warnings_;
  Eigen::MatrixXd extra_values_;    ///< extra coordinates × modes
  const DofMap* whole_ = nullptr;   ///< the whole mesh's coordinates on one process (null under mpirun: rank_dofs())
};

/// The factor of K − σM, the eigen-solve on it, the bounds with it and, when asked, the
/// condensation on it: every stage that needs the factor, once, whatever the solver. A PETSc,
/// MUMPS or SLEPc call that fails becomes a status, as the other solvers' failures are.
bool ModalSolver::solve_bound_and_condense(const SolvedCoordinates& dofs, const RigidMotions& rigid, Pencil& pencil, Accuracy& accuracy) {
  const int wanted = std::max(problem_.expected_rigid, 0) + options_.modes;
  const bool dense = dofs.n <= kDenseLimit || (2 * wanted >= dofs.n && dofs.n <= kDenseAllModesLimit);
  // SLEPc's Krylov-Schur needs MUMPS's factor, and under mpirun every factor is MUMPS's: it is
  // the one that factors and solves on all ranks
  const bool petsc = !dense && (eigensolver_ == SolveOptions::Eigensolver::slepc || mpi_ranks() > 1);
  try {
    const std::unique_ptr<ShiftedFactor> factor = eigensolve(dofs, rigid, pencil, dense);
    if (!factor) return false;
    accuracy = bound_errors(pencil, *factor, s_.shift, lambda_, phi_);
    if (options_.condense) condense_onto_lumped(dofs, pencil, *factor);
    return true;
  } catch (const std::runtime_error& e) {
    if (!petsc || dynamic_cast<const io::InputError*>(&e)) throw;
    s_.message = std::string("the PETSc solve failed: ") + e.what();
    clock_.done("lanczos", "failed");
    return false;
  }
}

/// The modes: every one by a dense solve of a small pencil (gathered whole on rank 0), else the
/// iterative eigensolver on the factor. Returns the factor (null, with s_.message, on failure).
std::unique_ptr<ShiftedFactor> ModalSolver::eigensolve(const SolvedCoordinates& dofs, const RigidMotions& rigid, Pencil& pencil, bool dense) {
  std::unique_ptr<ShiftedFactor> factor;
  RitzPairs pairs;
  if (dense) {
    pencil.gather_whole();
    const Eigen::MatrixXd k = pencil.K(), m = pencil.M();
    pairs = dense_modes(k, m);
    s_.solver = pairs.solver;
    if (pairs.status != EigenStatus::converged) {
      s_.message = pairs.message;
      return nullptr;
    }
    nev_ = dofs.n;
    s_.n_requested = s_.n_converged = dofs.n;
    s_.n_asked = options_.modes;
    clock_.done("dense eigen-solve", pairs.detail);
    factor = dense_factor(k, m, s_.shift);
  } else {
    factor = factor_pencil(pencil);
    if (!factor) return nullptr;
    const IterationPlan plan = plan_iteration(problem_, dofs, rigid, pencil, options_, s_);
    pairs = iterate(eigensolver_, *factor, pencil, s_.shift, plan, options_, [this](const std::string& line) { clock_.say(line); });
    s_.solver = pairs.solver;
    s_.n_converged = pairs.n_converged;
    s_.n_operator_applications = pairs.n_solves;
    if (pairs.status != EigenStatus::converged) {
      s_.message = pairs.message;
      clock_.done("lanczos", "failed");
      return nullptr;
    }
    nev_ = plan.nev + static_cast<int>(plan.rigid.cols());
    clock_.done("lanczos", std::to_string(nev_) + " modes, " + pairs.detail);
  }
  lambda_ = std::move(pairs.lambda);
  phi_ = std::move(pairs.vectors);
  return factor;
}

/// CHOLMOD's factor on one process; MUMPS's for SLEPc and under mpirun (on every rank).
std::unique_ptr<ShiftedFactor> ModalSolver::factor_pencil(Pencil& pencil) {
  const bool mumps = eigensolver_ == SolveOptions::Eigensolver::slepc || mpi_ranks() > 1;
  FactorFailure failure = FactorFailure::none;
  std::string why;
  std::unique_ptr<ShiftedFactor> factor;
  if (mumps) {
    s_.ranks = mpi_ranks();
    factor = mumps_factor(pencil, s_.shift, failure, why);
  } else {
    factor = cholmod_factor(pencil, s_.shift, failure);
  }
  if (!factor) {
    if (failure == FactorFailure::indefinite) {
      not_factored(why);
    } else {
      s_.message = "K - sigma M could not be factored: " + why;
      clock_.done("factorization", "failed");
    }
    return nullptr;
  }
  s_.factor_entries = factor->stored_entries();
  clock_.done("factorization", factor->name() + " of K - sigma M, sigma = " + io::format_number(s_.shift) + ", " +
                                   io::format("%.4g", s_.factor_entries) + " entries in the factor");
  return factor;
}

void ModalSolver::not_factored(const std::string& why) {
  s_.message = "K - sigma M (sigma = " + io::format_number(s_.shift) + " rad^2/s^2) could not be factored" +
               (why.empty() ? std::string() : " (" + why + ")") +
               ": it is not positive definite (a negative stiffness, or a shift so "
               "close to the rigid-body eigenvalue 0 that K - sigma M is singular to working precision; the default "
               "shift here is " + io::format("%.4g", default_shift()) + " rad^2/s^2)";
  clock_.done("factorization", "failed");
}

/// The condensed stiffness between the reference nodes and the calibrated model on the bodies'
/// fitted motions (condensation.hpp), on the solve's factor.
void ModalSolver::condense_onto_lumped(const SolvedCoordinates& dofs, const Pencil& pencil, const ShiftedFactor& factor) {
  const int rounds = condense(problem_, dofs, pencil, factor, s_);
  const std::string n_extra = std::to_string(dofs.n_extra);
  if (rounds >= 0)
    clock_.done("condensation", n_extra + " extra coordinates, " + std::to_string(rounds) + " refinement rounds of " + n_extra + " solves");
  const CalibrationCost cost = calibrate(problem_, dofs, whole_, pencil, factor, s_);
  if (cost.right_hand_sides > 0)
    clock_.done("calibration", std::to_string(cost.right_hand_sides) + " right-hand sides, " + std::to_string(cost.rounds) +
                                   " refinement rounds: the FE stiffness on the bodies' fitted motions");
}

void ModalSolver::describe_problem() {
  s_.order = problem_.order;
  s_.curved = problem_.mesh.curved() && problem_.order == 2;
  s_.n_cells = problem_.mesh.n_cells();
  s_.n_nodes = problem_.mesh.n_nodes();
  s_.expected_rigid = problem_.expected_rigid;
  s_.residual_tolerance = options_.residual_tolerance;
  s_.orthogonality_tolerance = options_.orthogonality_tolerance;
  s_.min_digits_required = options_.min_digits;
  for (const ReferenceNode& r : problem_.teeth_nodes) s_.teeth_node_offset.push_back(r.offset);
  for (const Group& g : problem_.mesh.groups) s_.group_names.push_back(g.name);
  // Nearly incompressible solids lock on low-order tetrahedra: the volumetric strain cannot
  // vanish cell by cell, so the solid is too stiff and its frequencies too high.
  const double locking = problem_.order == 1 ? 0.45 : 0.495;
  for (std::size_t g = 0; g < problem_.mesh.groups.size(); ++g)
    if (problem_.materials[g].poisson_ratio >= locking)
      warnings_.push_back({SolverWarning::Kind::volumetric_locking, -1, static_cast<int>(g), problem_.materials[g].poisson_ratio, locking});
}

/// −(0.2 · 2π f_estimate)²: well below the first flexible mode, far enough from the rigid ones.
double ModalSolver::default_shift() const {
  const double f_estimate = problem_.frequency_estimate_hz > 0.0 ? problem_.frequency_estimate_hz : 100.0;
  return -std::pow(0.2 * 2.0 * M_PI * f_estimate, 2);
}

/// The modes reported: the rigid ones, `modes` flexible ones, and the rest of a cluster.
void ModalSolver::select_modes(Accuracy& accuracy, int n) {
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
  using Kind = SolverWarning::Kind;
  if (count == nev_ && nev_ < n - 2) warnings_.push_back({Kind::cluster_continues, -1, -1, static_cast<double>(nev_)});
  if (n_rigid + options_.modes > nev_ && nev_ < n) warnings_.push_back({Kind::few_converged, -1, -1, static_cast<double>(nev_ - n_rigid)});
  if (problem_.expected_rigid >= 0 && n_rigid != problem_.expected_rigid)
    warnings_.push_back({Kind::rigid_count, -1, -1, static_cast<double>(n_rigid), static_cast<double>(problem_.expected_rigid)});
  // A shift far below the band crowds the shifted eigenvalues 1/(λ − σ) together (a relative
  // spread of λ_top / (λ_top − σ)), and Lanczos can then miss modes without a sign.
  const double top = lambda_(std::max(count - 1, 0));
  if (count > n_rigid && -s_.shift > 10.0 * top) warnings_.push_back({Kind::far_shift, -1, -1, s_.shift, top, default_shift()});
  lambda_.conservativeResize(count);
  accuracy.bound.conservativeResize(count);
  phi_.conservativeResize(Eigen::NoChange, count);
  if (modes_on_ranks()) {  // phi_ has no rows: the modes are on the ranks
    std::vector<int> first(static_cast<std::size_t>(count));
    std::iota(first.begin(), first.end(), 0);
    reorder_kept_modes(first, std::vector<double>(first.size(), 1.0));
  }
  s_.eigenvalues = lambda_;
  if (options_.keep_matrices) s_.vectors = modes_on_ranks() ? gather_kept_modes() : phi_;
  s_.frequencies_hz.resize(count);
  for (int j = 0; j < count; ++j) s_.frequencies_hz(j) = j < n_rigid ? 0.0 : std::sqrt(std::max(lambda_(j), 0.0)) / (2.0 * M_PI);
}

/// Each mode's sign fixed: its largest displacement component over the FE coordinates (a tied one
/// through its constraint line, as AffineConstraints::distribute() sums it; the first in the FE
/// numbering on a tie) is positive. Then the extra coordinates' values, which the fitted motions
/// start from. Under mpirun each rank gives its largest value, free or tied, and the last rank
/// the reference and extra rows: the same rule (rank_modes.hpp).
void ModalSolver::orient_modes(const SolvedCoordinates& dofs) {
  const int count = static_cast<int>(lambda_.size());
  std::vector<double> sign(static_cast<std::size_t>(count), 1.0);
  extra_values_.resize(dofs.n_extra, count);
  if (!whole_) {
    const ModeExtremes extremes = kept_extremes(dofs.n - dofs.n_extra);
    for (int j = 0; j < count; ++j)
      if (extremes.value[static_cast<std::size_t>(j)] < 0.0) sign[static_cast<std::size_t>(j)] = -1.0;
    for (int j = 0; j < count; ++j) extra_values_.col(j) = sign[static_cast<std::size_t>(j)] * extremes.tail.col(j);
    std::vector<int> same(static_cast<std::size_t>(count));
    std::iota(same.begin(), same.end(), 0);
    reorder_kept_modes(same, sign);
  } else {
    using Index = DofMap::Index;
    const DofMap& map = *whole_;
    const auto value = [&](Index i, int j) {
      if (map.reduced[i] >= 0) return phi_(map.reduced[i], j);
      double v = map.constraints.get_inhomogeneity(i);
      if (const auto* line = map.constraints.get_constraint_entries(i))
        for (const auto& [column, weight] : *line) v += phi_(map.reduced[column], j) * weight;
      return v;
    };
    for (int j = 0; j < count; ++j) {
      double largest = 0.0;
      for (Index i = 0; i < map.n_fe; ++i)
        if (const double v = value(i, j); std::abs(v) > std::abs(largest)) largest = v;
      if (largest < 0.0) sign[static_cast<std::size_t>(j)] = -1.0;
    }
    for (int j = 0; j < count; ++j)
      for (int a = 0; a < dofs.n_extra; ++a) extra_values_(a, j) = sign[static_cast<std::size_t>(j)] * value(map.n_fe + static_cast<Index>(a), j);
    for (int j = 0; j < count; ++j) phi_.col(j) *= sign[static_cast<std::size_t>(j)];
  }
  const auto fitted = problem_.extra.size() - 6 * problem_.teeth_nodes.size();
  s_.coordinates.assign(problem_.extra.begin(), problem_.extra.begin() + static_cast<std::ptrdiff_t>(fitted));
  s_.fitted = extra_values_.topRows(static_cast<Eigen::Index>(fitted));
}

/// The mode fields on the whole mesh, for the outputs: on one process by constraints.distribute;
/// under mpirun joined on rank 0 from the ranks' cells and kept modes (body_fit.hpp).
void ModalSolver::reconstruct_fields() {
  const int count = static_cast<int>(lambda_.size());
  if (!whole_) {
    std::unique_ptr<Discretisation> fields = gather_fields(count);
    fields->frequencies_hz = s_.frequencies_hz;
    s_.fields = std::move(fields);
    return;
  }
  using namespace dealii;
  const DofMap& dofs = *whole_;
  dofs.fields->modes.resize(static_cast<std::size_t>(count));
  for (int j = 0; j < count; ++j) {
    Vector<double> full(dofs.n_total);
    for (DofMap::Index i = 0; i < dofs.n_total; ++i)
      if (dofs.reduced[i] >= 0) full[i] = phi_(dofs.reduced[i], j);
    dofs.constraints.distribute(full);
    Vector<double>& fe_part = dofs.fields->modes[static_cast<std::size_t>(j)];
    fe_part.reinit(dofs.n_fe);
    for (DofMap::Index i = 0; i < dofs.n_fe; ++i) fe_part[i] = full[i];
  }
  dofs.fields->frequencies_hz = s_.frequencies_hz;
  s_.fields = dofs.fields;
}

/// Rank 0's piece of the mode fields as the solution's (field_pieces.hpp; an empty one when rank 0
/// has no cells), the other ranks keeping theirs.
void ModalSolver::keep_piece(std::unique_ptr<Discretisation> piece) {
  if (!piece) piece = std::make_unique<Discretisation>(problem_.order);
  piece->frequencies_hz = s_.frequencies_hz;
  piece->pieces = mpi_ranks();
  s_.fields = std::move(piece);
}

void ModalSolver::finish() {
  s_.warnings = warnings_;
  if (warnings_.empty()) {
    s_.status = Status::success;
  } else {
    s_.status = Status::inaccurate;
    for (const auto& w : warnings_) s_.message += (s_.message.empty() ? "" : "; ") + to_string(w, s_);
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
  const auto first_teeth_node = n_extra - 6 * static_cast<Eigen::Index>(p.teeth_nodes.size());
  for (const ReferenceNode& r : p.teeth_nodes)
    if (r.offset < first_teeth_node)
      throw io::InputError(where + ": teeth node '" + r.name + "' must have its 6 coordinates among the last " +
                               std::to_string(6 * p.teeth_nodes.size()) + " extra coordinates",
                           "Problem::teeth_nodes");
  std::vector<ReferenceNode> all = p.references;
  all.insert(all.end(), p.teeth_nodes.begin(), p.teeth_nodes.end());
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
