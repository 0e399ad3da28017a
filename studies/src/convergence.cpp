#include "gearvib/studies/convergence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/generate_mesh.hpp"
#include "gearvib/fem/layout.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/system.hpp"
#include "gearvib/studies/health.hpp"
#include "gearvib/studies/mode_sets.hpp"

namespace gearvib::studies {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string g(double v) { return io::format("%.6g", v); }

/// Matches the flexible modes of `run` to `reference`: by shape (compare::pair_modes()) when
/// there are fitted coordinates, else by order.
void match(const compare::ModeSet& reference, const compare::ModeSet& run, const Eigen::MatrixXd& w,
           const compare::PairingOptions& pairing, std::vector<int>& partner, std::vector<double>& mac) {
  const int k = static_cast<int>(reference.frequencies_hz.size());
  if (w.size() == 0) {
    partner.assign(static_cast<std::size_t>(k), -1);
    mac.assign(static_cast<std::size_t>(k), NAN);
    for (int i = 0; i < k && i < run.frequencies_hz.size(); ++i) partner[static_cast<std::size_t>(i)] = i;
    return;
  }
  compare::ModePairing p = compare::pair_modes(reference, run, w, pairing);
  partner = std::move(p.partner);
  mac = std::move(p.mac);
}

/// One rung: the problem made, solved and measured.
ConvergenceRun solve_run(const Ladder& ladder, const ConvergenceOptions& o, int order, double h,
                         const std::string& run_name, Status& status, std::string& message) {
  const auto t0 = std::chrono::steady_clock::now();
  const fem::Problem problem = ladder.problem(order, h);
  const double h_rep = fem::representative_size(problem.mesh);
  fem::SolveOptions so = o.fe;
  so.modes = o.modes + o.extra_modes;
  so.keep_fields = false;  // a ladder compares frequencies and fitted shapes
  so.progress = [&](const std::string& line) {
    if (o.progress) o.progress(run_name + ": " + line);
  };
  const fem::Solution sol = fem::solve(problem, so);
  ConvergenceRun r;
  r.order = order;
  r.h = h;
  r.name = "P" + std::to_string(order) + ", h = " + g(h) + " m";
  r.cells = problem.mesh.n_cells();
  r.h_rep = h_rep;
  r.seconds = seconds_since(t0);
  for (const auto& c : sol.costs) r.peak_mb = std::max(r.peak_mb, c.peak_rss_mb);
  r.dofs = sol.n_dofs;
  if (sol.status == Status::failed) {
    status = Status::failed;
    message = "FE solve P" + std::to_string(order) + " h = " + io::format("%g", h) + " failed: " + sol.message;
    return r;
  }
  r.flexible = flexible_modes(fe_mode_set(sol));
  r.max_residual = sol.max_residual;
  r.orthogonality = sol.orthogonality;
  r.n_rigid = sol.n_rigid;
  r.expected_rigid = sol.expected_rigid;
  r.warnings = fe_health_warnings(sol);
  return r;
}

/// The Richardson limit of every measured mode from the three finest sizes of the highest
/// order, on the representative sizes (a mesher's size field saturates on thin features: the
/// asked h is not the mesh's h); a mode without partner in one of them takes the finest run's
/// value.
void extrapolate(Convergence& c, const compare::ModeSet& reference) {
  std::vector<const ConvergenceRun*> ladder;
  for (const ConvergenceRun& r : c.runs)
    if (r.order == c.top_order) ladder.push_back(&r);
  const int nl = static_cast<int>(ladder.size());
  c.extrapolated = nl >= 3 && ladder[nl - 3]->h_rep > ladder[nl - 2]->h_rep && ladder[nl - 2]->h_rep > ladder[nl - 1]->h_rep;
  c.limits.assign(static_cast<std::size_t>(c.modes), {});
  c.limit_notes.assign(static_cast<std::size_t>(c.modes), "");
  for (int i = 0; i < c.modes; ++i) {
    auto& l = c.limits[static_cast<std::size_t>(i)];
    auto& note = c.limit_notes[static_cast<std::size_t>(i)];
    if (!c.extrapolated) {
      // one run has no spread to measure: the uncertainty is not available (NaN), not zero
      l = {reference.frequencies_hz(i), 0.0, false, std::numeric_limits<double>::quiet_NaN()};
      note = "finest run";
      continue;
    }
    const double h[3] = {ladder[nl - 3]->h_rep, ladder[nl - 2]->h_rep, ladder[nl - 1]->h_rep};
    const double f[3] = {ladder[nl - 3]->frequency_hz(i), ladder[nl - 2]->frequency_hz(i), ladder[nl - 1]->frequency_hz(i)};
    if (std::isnan(f[0]) || std::isnan(f[1])) {
      l = {f[2], 0.0, false, std::numeric_limits<double>::quiet_NaN()};
      note = "finest run (no partner on a coarser size)";
      continue;
    }
    l = compare::richardson(h, f, 2.0);
    note = l.observed ? io::format("%.2f", l.order) : io::format("%.0f", l.order) + " (assumed)";
    // straight-sided cells on curved boundaries give order 2 to P1 and P2 alike (up to 2p on
    // smooth exact geometry): an observed order outside [1, 2 x order + 1] is the ladder's noise
    const double p_max = 2.0 * c.top_order + 1.0;
    if (l.observed && (l.order < 1.0 || l.order > p_max)) {
      note += " (outside 1-" + g(p_max) + " that P" + std::to_string(c.top_order) + " allows: unreliable)";
      c.warnings.push_back("mode " + std::to_string(c.mode_number(i)) + ": observed order " + io::format("%.2g", l.order) + " outside 1-" +
                           g(p_max) + ": the limit " + io::format("%.6g Hz", l.limit) + " is unreliable (+/- " +
                           io::format("%.2g Hz", l.uncertainty) + ")");
    }
  }
  if (c.extrapolated)
    for (int k = nl - 2; k < nl; ++k)
      if (ladder[k - 1]->h_rep < 1.15 * ladder[k]->h_rep)
        c.warnings.push_back("representative sizes " + io::format("%.3g", 1e3 * ladder[k - 1]->h_rep) + " and " +
                             io::format("%.3g mm", 1e3 * ladder[k]->h_rep) +
                             " differ by less than 15 %: the mesher's sizing saturates there, and the extrapolation "
                             "amplifies their noise; give --sizes that differ more (finer ones)");
}

}  // namespace

void ConvergenceOptions::validate() const {
  for (double h : sizes)
    io::require(h > 0.0 && std::isfinite(h), "ConvergenceOptions", "sizes", io::format_number(h), "every size must be > 0 m");
  io::require(!orders.empty(), "ConvergenceOptions", "orders", "{}", "needs at least one element order");
  for (int p : orders)
    io::require(p == 1 || p == 2, "ConvergenceOptions", "orders", std::to_string(p), "an element order is 1 or 2");
  io::require(modes >= 1 && modes <= 200, "ConvergenceOptions", "modes", std::to_string(modes), "must lie in [1, 200]");
  io::require(extra_modes >= 0, "ConvergenceOptions", "extra_modes", std::to_string(extra_modes), "must be >= 0");
  io::require(lumped_repeats >= 1, "ConvergenceOptions", "lumped_repeats", std::to_string(lumped_repeats), "must be >= 1");
  io::require(pairing.mac_floor >= 0.0 && pairing.mac_floor <= 1.0, "PairingOptions", "mac_floor",
              io::format_number(pairing.mac_floor), "must lie in [0, 1]");
  fe.validate();
  lumped.validate();
}

double ConvergenceRun::frequency_hz(int i) const {
  const int m = match[static_cast<std::size_t>(i)];
  return m >= 0 ? flexible.frequencies_hz(m) : NAN;
}

double Convergence::relative_error(double hz, int i) const {
  const double limit = limits[static_cast<std::size_t>(i)].limit;
  return (hz - limit) / limit;
}

Convergence converge(const Ladder& ladder, const ConvergenceOptions& o) {
  o.validate();
  Convergence c;
  c.source = ladder.source;
  c.title = ladder.title;
  c.geometry = ladder.geometry;
  c.pairing = o.pairing;
  c.matched_by_shape = ladder.weight.size() > 0;
  c.lumped_tolerance = o.lumped.accuracy_tolerance;
  c.fe_tolerance = o.fe.residual_tolerance;
  c.sizes = o.sizes;
  std::sort(c.sizes.rbegin(), c.sizes.rend());
  c.orders = o.orders;
  std::sort(c.orders.begin(), c.orders.end());
  c.orders.erase(std::unique(c.orders.begin(), c.orders.end()), c.orders.end());
  c.top_order = c.orders.back();
  if (c.sizes.empty()) throw io::InputError("ConvergenceOptions::sizes = {}: a ladder needs at least one size", "ConvergenceOptions::sizes");

  if (o.warm_up) {
    fem::SolveOptions so = o.fe;
    so.modes = 1;
    so.keep_fields = false;
    fem::solve(ladder.problem(c.orders.front(), c.sizes.front()), so);
  }
  const std::size_t n_runs = c.orders.size() * c.sizes.size();
  for (int order : c.orders)
    for (double h : c.sizes) {
      const std::string run_name = "run " + std::to_string(c.runs.size() + 1) + " of " + std::to_string(n_runs) +
                                   ", P" + std::to_string(order) + ", h = " + g(h) + " m";
      ConvergenceRun r = solve_run(ladder, o, order, h, run_name, c.status, c.message);
      if (c.status == Status::failed) return c;
      const auto& hz = r.flexible.frequencies_hz;
      if (o.progress)
        o.progress(run_name + ": " + std::to_string(r.dofs) + " coordinates, " + g(r.seconds) + " s, first flexible " +
                   g(hz.size() ? hz(0) : 0.0) + " Hz");
      if (o.warning)
        for (const auto& w : r.warnings) o.warning(r.name + ": " + w);
      c.runs.push_back(std::move(r));
    }

  // ---- match every run's modes to the reference (highest order, finest size)
  const ConvergenceRun& ref = c.runs.back();
  c.modes = std::min<int>(o.modes, static_cast<int>(ref.flexible.frequencies_hz.size()));
  c.n_rigid = ref.n_rigid;
  compare::ModeSet reference;
  reference.frequencies_hz = ref.flexible.frequencies_hz.head(c.modes);
  reference.shapes = ref.flexible.shapes.leftCols(c.modes);
  for (ConvergenceRun& r : c.runs) match(reference, r.flexible, ladder.weight, o.pairing, r.match, r.match_mac);
  extrapolate(c, reference);

  // ---- the lumped model against the same limits (its partner of each reference mode)
  if (ladder.lumped && c.matched_by_shape) {
    LumpedEstimate e = ladder.lumped->estimate;
    std::vector<int> partner;
    std::vector<double> mac;
    match(reference, ladder.lumped->flexible, ladder.weight, o.pairing, partner, mac);
    e.hz.assign(static_cast<std::size_t>(c.modes), NAN);
    e.mac.assign(static_cast<std::size_t>(c.modes), NAN);
    for (int i = 0; i < c.modes; ++i)
      if (partner[static_cast<std::size_t>(i)] >= 0) {
        e.hz[static_cast<std::size_t>(i)] = ladder.lumped->flexible.frequencies_hz(partner[static_cast<std::size_t>(i)]);
        e.mac[static_cast<std::size_t>(i)] = mac[static_cast<std::size_t>(i)];
      }
    c.lumped = std::move(e);
  }
  return c;
}

void check_convergence_scene(const lumped::Scene& scene, const std::string& scene_path) {
  if (scene.fem.mesh_file)
    throw io::InputError(scene_path + ": [fem] mesh_file = " + *scene.fem.mesh_file +
                         ": convergence refines the mesh it generates from the scene; a mesh file is one fixed mesh "
                         "(solve meshes of several sizes with 'gearvib fem --mesh' instead)");
}

Convergence scene_convergence(const lumped::Scene& scene, const std::string& scene_path, const ConvergenceOptions& options) {
  options.validate();
  check_convergence_scene(scene, scene_path);
  const fem::Layout layout = fem::make_layout(scene, scene_path);
  ConvergenceOptions o = options;
  if (o.sizes.empty()) {
    // Default ladder: the three coarsest of h0 x 2, sqrt 2, 1, 1/sqrt 2, 1/2 whose meshes'
    // representative sizes each fall by at least 15 % (a mesher's sizing saturates on thin
    // bodies, so asked sizes that differ can give meshes that barely do). Meshing is cheap
    // against the solves; a size that cannot fit this machine ends the search.
    const fem::MeshOptions base = fem::scene_mesh_options(scene, layout);
    const int top = *std::max_element(o.orders.begin(), o.orders.end());
    double last_rep = std::numeric_limits<double>::infinity();
    std::string seen;
    for (const double factor : {2.0, std::sqrt(2.0), 1.0, 1.0 / std::sqrt(2.0), 0.5}) {
      const double h = factor * base.element_size;
      try {
        fem::check_mesh_fits(layout, h, top, scene_path);
      } catch (const io::InputError&) {
        break;
      }
      fem::MeshOptions mo = base;
      mo.element_size = h;
      mo.order = 1;  // the corner mesh gives the size
      const double rep = fem::representative_size(fem::generate_mesh(layout, mo));
      seen += (seen.empty() ? "" : ", ") + io::format("%.3g", 1e3 * h) + " -> " + io::format("%.3g", 1e3 * rep);
      if (rep < last_rep / 1.15) {
        o.sizes.push_back(h);
        last_rep = rep;
      }
      if (o.sizes.size() == 3) break;
    }
    if (o.progress) o.progress("default ladder: asked -> representative size (mm) " + seen + "; solving at " + [&] {
                                 std::string list;
                                 for (double h : o.sizes) list += (list.empty() ? "" : ", ") + io::format("%.3g mm", 1e3 * h);
                                 return list;
                               }());
    if (o.sizes.empty()) o.sizes = {base.element_size};
  }
  for (int order : o.orders)  // a size that cannot fit stops the run before the ladder starts
    for (double h : o.sizes) fem::check_mesh_fits(layout, h, order, scene_path);

  // ---- the lumped model, timed over repeated solves (one takes about a millisecond)
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  const lumped::System system = lumped::assemble(train);
  const lumped::ModalResult modes = lumped::solve_modes(system, o.lumped);
  if (modes.status == Status::failed) {
    Convergence c;
    c.status = Status::failed;
    c.message = "the modal solve failed: " + modes.message;
    return c;
  }
  if (modes.status == Status::inaccurate && o.warning) o.warning("lumped model: " + modes.message);
  Ladder ladder;
  ladder.source = scene_path;
  ladder.title = scene.title;
  const lumped::System springs = lumped::assemble_springs(train);
  ladder.weight = springs.mass.asDiagonal();
  Ladder::Lumped lumped;
  lumped.flexible = flexible_modes(lumped_mode_set(system, modes, springs.full_coordinates));
  lumped.estimate.coordinates = system.n_dofs();
  lumped.estimate.max_residual = modes.max_residual;
  lumped.estimate.orthogonality = modes.orthogonality_error;
  lumped.estimate.n_rigid = modes.n_rigid;
  lumped.estimate.warnings = lumped_health_warnings(modes, o.lumped);
  {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < o.lumped_repeats; ++k) lumped::solve_modes(lumped::assemble(lumped::make_gear_train(scene)), o.lumped);
    lumped.estimate.seconds = seconds_since(t0) / o.lumped_repeats;
  }
  ladder.lumped = std::move(lumped);
  ladder.geometry = scene.fem.geometry == lumped::Geometry::curved ? "P2 cells curved (isoparametric, on the true round faces), P1 cells straight-sided"
                                                                   : "straight-sided cells (every round face a polygon)";
  if (scene.fem.corner_refinement < 1.0 && !layout.shafts.empty())
    ladder.geometry += io::format("; cells of %.3g x h at the shaft-disc corners, growing to h", scene.fem.corner_refinement);
  ladder.problem = [&](int order, double h) {
    lumped::Scene s = scene;
    s.fem.order = order;
    s.fem.element_size = h;
    return fem::make_problem(s, fem::scene_mesh(s, scene_path), scene_path);
  };
  // A size above the thinnest part leaves under one element through it: run, and flagged.
  const double thinnest = 2.0 * layout.default_element_size();
  std::string coarse;
  for (double h : o.sizes)
    if (h > thinnest) coarse += (coarse.empty() ? "" : ", ") + io::format("%.3g mm", 1e3 * h);
  Convergence c = converge(ladder, o);
  if (!coarse.empty())
    c.warnings.push_back("element sizes " + coarse + " exceed the thinnest part of the scene (" + io::format("%.3g mm", 1e3 * thinnest) +
                         "): under one element through it, a mesh far from the converged limit (give sizes below it)");
  return c;
}

}  // namespace gearvib::studies
