#include "gearvib/studies/update.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "gearvib/compare/mac.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/problem.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/studies/attribution.hpp"
#include "gearvib/studies/mode_sets.hpp"

namespace gearvib::studies {

const char* to_string(UpdatedParameter::Fate fate) {
  switch (fate) {
    case UpdatedParameter::Fate::fitted: return "fitted";
    case UpdatedParameter::Fate::on_lower_bound: return "on the lower bound";
    case UpdatedParameter::Fate::on_upper_bound: return "on the upper bound";
    case UpdatedParameter::Fate::unseen: return "not seen by the modes";
    case UpdatedParameter::Fate::zero: return "zero in the scene";
  }
  return "";
}

void UpdateOptions::validate() const {
  const auto number = [](double v) { return io::format_number(v); };
  io::require(regularisation >= 0.0 && std::isfinite(regularisation), "UpdateOptions", "regularisation", number(regularisation), "must be >= 0");
  io::require(min_factor > 0.0 && min_factor < 1.0, "UpdateOptions", "min_factor", number(min_factor), "must lie in (0, 1)");
  io::require(max_factor > 1.0 && std::isfinite(max_factor), "UpdateOptions", "max_factor", number(max_factor), "must be > 1");
  io::require(mac_floor > 0.0 && mac_floor <= 1.0, "UpdateOptions", "mac_floor", number(mac_floor), "must lie in (0, 1]");
  io::require(min_rigidity >= 0.0 && min_rigidity <= 1.0, "UpdateOptions", "min_rigidity", number(min_rigidity), "must lie in [0, 1]");
  io::require(band_max_hz >= 0.0, "UpdateOptions", "band_max_hz", number(band_max_hz), "must be >= 0 (0: every mode)");
  io::require(band_min_hz >= 0.0 && (band_max_hz == 0.0 || band_min_hz < band_max_hz), "UpdateOptions", "band_min_hz",
              number(band_min_hz), "must be >= 0 Hz and below band_max_hz");
  io::require(max_iterations >= 1, "UpdateOptions", "max_iterations", std::to_string(max_iterations), "must be >= 1");
  io::require(max_rounds >= 1, "UpdateOptions", "max_rounds", std::to_string(max_rounds), "must be >= 1");
  io::require(deadband >= 0.0 && deadband < 1.0, "UpdateOptions", "deadband", number(deadband), "must lie in [0, 1)");
  io::require(unseen >= 0.0 && unseen < 1.0, "UpdateOptions", "unseen", number(unseen), "must lie in [0, 1)");
  for (const auto& [mode, w] : weights)
    io::require(mode >= 1 && w >= 0.0 && std::isfinite(w), "UpdateOptions", "weights", std::to_string(mode) + " = " + number(w),
                "a weight is >= 0 on an FE mode >= 1");
}

namespace {

/// K(y) = K_0 + Σ_p (e^{y_p} − 1) K_p on the solved coordinates of the scene's lumped model.
struct Parametrised {
  lumped::System base;
  std::vector<Eigen::MatrixXd> k;  // per fitted parameter: its stiffness at y = 0
  lumped::System at(const Eigen::VectorXd& y) const {
    lumped::System s = base;
    for (std::size_t p = 0; p < k.size(); ++p) s.stiffness += (std::exp(y(static_cast<Eigen::Index>(p))) - 1.0) * k[p];
    return s;
  }
};

/// The lumped model at one iterate: its modes, on the targets' coordinates too.
struct State {
  Eigen::VectorXd y;
  lumped::System system;
  lumped::ModalResult modes;
  compare::ModeSet set;
  std::vector<int> lumped_of;  // per used target: the lumped flexible mode that follows it, −1 lost
  Eigen::VectorXd r;           // weighted relative frequency residuals of the used targets
  double cost = 0.0;
};

class Fit {
 public:
  Fit(const Parametrised& model, const compare::ModeSet& targets, const std::vector<lumped::Coordinate>& coordinates,
      const Eigen::MatrixXd& weight, const UpdateOptions& o)
      : model_(model), targets_(targets), coordinates_(coordinates), weight_(weight), o_(o) {}

  int solves = 0;
  std::vector<int> used;         // flexible target modes in the residual
  Eigen::VectorXd mode_weight;   // per used target

  State evaluate(const Eigen::VectorXd& y) {
    State s;
    s.y = y;
    s.system = model_.at(y);
    s.modes = lumped::solve_modes(s.system);
    ++solves;
    s.set = lumped_mode_set(s.system, s.modes, coordinates_);
    if (s.modes.status == Status::failed) {
      s.cost = std::numeric_limits<double>::infinity();
      return s;
    }
    // Re-paired with the FE modes at every step: a step that leaves a fitted FE mode without its
    // partner is not taken.
    s.lumped_of.assign(used.size(), -1);
    const std::vector<int> partner = fe_partners(s, /*banded=*/false);  // a fitted mode may leave the band
    for (std::size_t u = 0; u < used.size(); ++u)
      for (std::size_t k = 0; k < partner.size(); ++k)
        if (partner[k] == used[u]) s.lumped_of[u] = static_cast<int>(k);
    s.r.resize(static_cast<Eigen::Index>(used.size()));
    for (std::size_t u = 0; u < used.size(); ++u) {
      if (s.lumped_of[u] < 0) {
        s.cost = std::numeric_limits<double>::infinity();
        return s;
      }
      const double f_fe = target_hz(used[u]);
      // Soft-thresholded: a difference within the dead band is left to the FE's own error.
      const double delta = (lumped_hz(s, s.lumped_of[u]) - f_fe) / f_fe;
      s.r(static_cast<Eigen::Index>(u)) = mode_weight(static_cast<Eigen::Index>(u)) * (delta - std::clamp(delta, -o_.deadband, o_.deadband));
    }
    s.cost = s.r.squaredNorm() + o_.regularisation * o_.regularisation * y.squaredNorm();
    return s;
  }

  /// Per lumped flexible mode: its FE partner (flexible index, −1 none); `banded`: in the band only.
  std::vector<int> fe_partners(const State& s, bool banded) const {
    const compare::ModePairing match =
        compare::pair_modes(s.set, targets_, weight_, {o_.mac_floor, o_.cluster_gap, o_.min_rigidity, 0.1});
    std::vector<int> partner = match.partner;
    for (std::size_t k = 0; banded && k < partner.size(); ++k) {
      const double hz = lumped_hz(s, static_cast<int>(k));
      if ((o_.band_max_hz > 0.0 && hz > o_.band_max_hz) || hz < o_.band_min_hz) partner[k] = -1;
    }
    return partner;
  }

  /// d r_u / d y_p: w x_p φᵀK_pφ / (8π² f f_FE); with `banded`, 0 for a mode within the dead band.
  Eigen::MatrixXd jacobian(const State& s, bool banded = true) const {
    Eigen::MatrixXd j(static_cast<Eigen::Index>(used.size()), static_cast<Eigen::Index>(model_.k.size()));
    for (std::size_t u = 0; u < used.size(); ++u) {
      const int mode = s.modes.n_rigid + s.lumped_of[u];
      const Eigen::VectorXd phi = s.modes.shapes.col(mode);
      const double f = s.modes.frequencies_hz(mode);
      const double inside = banded && std::abs(f - target_hz(used[u])) <= o_.deadband * target_hz(used[u]) ? 0.0 : 1.0;
      for (std::size_t p = 0; p < model_.k.size(); ++p)
        j(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(p)) =
            inside * mode_weight(static_cast<Eigen::Index>(u)) * std::exp(s.y(static_cast<Eigen::Index>(p))) * phi.dot(model_.k[p] * phi) /
            (8.0 * M_PI * M_PI * f * target_hz(used[u]));
    }
    return j;
  }

  double target_hz(int flexible) const { return targets_.frequencies_hz(targets_.n_rigid + flexible); }
  static double lumped_hz(const State& s, int flexible) { return s.modes.frequencies_hz(s.modes.n_rigid + flexible); }
  int target_number(int flexible) const { return targets_.n_rigid + flexible + 1; }

 private:
  const Parametrised& model_;
  const compare::ModeSet& targets_;
  const std::vector<lumped::Coordinate>& coordinates_;
  const Eigen::MatrixXd& weight_;
  const UpdateOptions& o_;
};

/// Levenberg–Marquardt on one pairing, the bounds by projection (a parameter at a bound that the
/// gradient pushes outward is held for the step). Returns whether it converged.
bool minimise(Fit& fit, State& s, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const UpdateOptions& o, int round,
              Update& out) {
  const auto n = s.y.size();
  const double alpha2 = o.regularisation * o.regularisation;
  double mu = 1e-3;
  while (static_cast<int>(out.iterations.size()) < o.max_iterations) {
    const Eigen::MatrixXd j = fit.jacobian(s);
    const Eigen::MatrixXd a = j.transpose() * j + alpha2 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd g = j.transpose() * s.r + alpha2 * s.y;
    std::vector<Eigen::Index> free;
    for (Eigen::Index p = 0; p < n; ++p) {
      const bool held = (s.y(p) <= lo(p) + 1e-12 && g(p) > 0.0) || (s.y(p) >= hi(p) - 1e-12 && g(p) < 0.0);
      if (!held) free.push_back(p);
    }
    if (free.empty() || g(free).cwiseAbs().maxCoeff() <= 1e-15) return true;
    bool accepted = false;
    while (!accepted) {
      Eigen::MatrixXd af = a(free, free);
      af.diagonal() += mu * af.diagonal().cwiseMax(1e-12 * af.diagonal().maxCoeff());
      const Eigen::VectorXd step = af.ldlt().solve(-g(free));
      Eigen::VectorXd y = s.y;
      for (std::size_t q = 0; q < free.size(); ++q) y(free[q]) = std::clamp(y(free[q]) + step(static_cast<Eigen::Index>(q)), lo(free[q]), hi(free[q]));
      if ((y - s.y).cwiseAbs().maxCoeff() < 1e-13) return true;
      State trial = fit.evaluate(y);
      if (trial.cost < s.cost) {
        const double decrease = s.cost - trial.cost;
        s = std::move(trial);
        mu = std::max(mu / 3.0, 1e-12);
        out.iterations.push_back({round, s.cost, std::sqrt(s.r.squaredNorm() / std::max<Eigen::Index>(1, s.r.size())), mu,
                                  static_cast<int>(s.r.size())});
        if (decrease <= 1e-13 * s.cost || s.cost < 1e-30) return true;
        // Five steps that together lower the cost by less than 1e-5 of it: converged. (The dead
        // band's kinks can make the last steps crawl.)
        const std::size_t k = out.iterations.size();
        if (k > 5 && out.iterations[k - 6].round == round && out.iterations[k - 6].cost - s.cost <= 1e-5 * out.iterations[k - 6].cost)
          return true;
        accepted = true;
      } else {
        mu *= 4.0;
        if (mu > 1e10) return true;  // no step of any length lowers the cost: a minimum
      }
    }
  }
  return false;
}

/// The fit's modes: those it has, and each FE mode that pairs at `s` and is not in it yet (with a
/// weight > 0). Once in, a mode stays (a step that loses its partner is not taken), so that the
/// rounds end. Returns how many were added.
int choose_modes(Fit& fit, const State& s, const UpdateOptions& o) {
  std::vector<int> chosen = fit.used;
  for (const int target : fit.fe_partners(s, /*banded=*/true)) {
    if (target < 0 || std::find(chosen.begin(), chosen.end(), target) != chosen.end()) continue;
    const auto w = o.weights.find(fit.target_number(target));
    if (w == o.weights.end() || w->second > 0.0) chosen.push_back(target);
  }
  std::sort(chosen.begin(), chosen.end());
  const int added = static_cast<int>(chosen.size() - fit.used.size());
  fit.used = chosen;
  fit.mode_weight.resize(static_cast<Eigen::Index>(chosen.size()));
  for (std::size_t u = 0; u < chosen.size(); ++u) {
    const auto w = o.weights.find(fit.target_number(chosen[u]));
    fit.mode_weight(static_cast<Eigen::Index>(u)) = w == o.weights.end() ? 1.0 : w->second;
  }
  return added;
}

}  // namespace

Update fit_parameters(const lumped::Scene& scene, const compare::ModeSet& targets, const std::vector<lumped::Coordinate>& coordinates,
                      const Eigen::MatrixXd& weight, const UpdateOptions& o) {
  o.validate();
  if (scene.calibration)
    throw io::InputError("update: the scene has [calibration]: update fits the paper's lumped model's stiffnesses, which the "
                         "calibration replaces; remove [calibration] from the scene");
  const auto t0 = std::chrono::steady_clock::now();
  Update out;
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  std::vector<lumped::StiffnessKey> keys;
  if (o.parameters.empty()) {
    keys = lumped::stiffness_keys(scene);
  } else {
    for (const auto& path : o.parameters) {
      if (std::any_of(keys.begin(), keys.end(), [&](const auto& k) { return k.path == path; })) continue;  // named twice
      try {
        keys.push_back(lumped::stiffness_key(scene, path));
      } catch (const std::invalid_argument& e) {
        throw io::InputError(std::string("--parameters: ") + e.what());
      }
    }
  }
  // The stiffness of each key at the scene's values, and the factor it already has.
  Parametrised model;
  model.base = lumped::assemble(train);
  std::map<std::string, double> existing(scene.effective.factors.begin(), scene.effective.factors.end());
  std::vector<std::size_t> fitted;  // into out.parameters
  for (const auto& key : keys) {
    UpdatedParameter p;
    p.key = key;
    p.before = p.after = lumped::stiffness_of(train, key);
    p.factor = existing.count(key.path) ? existing.at(key.path) : 1.0;
    if (p.before == 0.0) {
      p.fate = UpdatedParameter::Fate::zero;
    } else {
      lumped::GearTrain without = train;
      lumped::scale_stiffness(without, key, 0.0);
      model.k.push_back(model.base.stiffness - lumped::assemble(without).stiffness);
      fitted.push_back(out.parameters.size());
    }
    out.parameters.push_back(p);
  }

  Fit fit(model, targets, coordinates, weight, o);
  const auto n = static_cast<Eigen::Index>(model.k.size());
  State start = fit.evaluate(Eigen::VectorXd::Zero(n));
  if (start.modes.status == Status::failed) {
    out.status = Status::failed, out.message = "the lumped solve of the scene failed: " + start.modes.message;
    return out;
  }
  choose_modes(fit, start, o);
  if (fit.used.empty()) {
    out.status = Status::failed;
    out.message = "no FE mode pairs with a lumped mode (weighted MAC >= " + io::format_number(o.mac_floor) +
                  ") while keeping its gear bodies >= " + io::percent(o.min_rigidity) + " rigid: nothing to fit";
    out.system = start.system, out.lumped = start.modes, out.solves = fit.solves, out.effective = scene.effective;
    return out;
  }
  start = fit.evaluate(start.y);
  // Sensitivities at the scene's values; a parameter the modes cannot see keeps its value.
  const Eigen::MatrixXd j0 = fit.jacobian(start, /*banded=*/false);
  const double largest = j0.colwise().norm().maxCoeff();
  std::vector<std::size_t> kept;
  for (Eigen::Index p = 0; p < n; ++p) {
    UpdatedParameter& up = out.parameters[fitted[static_cast<std::size_t>(p)]];
    up.sensitivity = j0.col(p).norm();
    if (!(up.sensitivity > o.unseen * largest)) up.fate = UpdatedParameter::Fate::unseen;
  }
  // Fit only the parameters the modes see.
  Parametrised seen;
  seen.base = model.base;
  std::vector<std::size_t> index;  // into out.parameters, per seen parameter
  std::vector<Eigen::Index> columns;
  for (Eigen::Index p = 0; p < n; ++p)
    if (out.parameters[fitted[static_cast<std::size_t>(p)]].fate == UpdatedParameter::Fate::fitted) {
      seen.k.push_back(model.k[static_cast<std::size_t>(p)]);
      index.push_back(fitted[static_cast<std::size_t>(p)]);
      columns.push_back(p);
    }
  out.singular_values = Eigen::JacobiSVD<Eigen::MatrixXd>(j0(Eigen::all, columns)).singularValues();
  const auto m = static_cast<Eigen::Index>(seen.k.size());
  Eigen::VectorXd lo(m), hi(m);
  for (Eigen::Index p = 0; p < m; ++p) {
    const double f = out.parameters[index[static_cast<std::size_t>(p)]].factor;
    lo(p) = std::log(o.min_factor / f), hi(p) = std::log(o.max_factor / f);
  }
  Fit inner(seen, targets, coordinates, weight, o);
  inner.used = fit.used, inner.mode_weight = fit.mode_weight;
  State s = inner.evaluate(Eigen::VectorXd::Zero(m));
  const State initial = s;
  bool converged = false, stable = false;
  for (int round = 1; round <= o.max_rounds && !stable; ++round) {
    converged = minimise(inner, s, lo.cwiseMin(0.0), hi.cwiseMax(0.0), o, round, out);
    stable = choose_modes(inner, s, o) == 0;
    s = inner.evaluate(s.y);
  }
  out.solves = fit.solves + inner.solves;
  if (!converged) out.status = Status::inaccurate, out.message = "the fit did not converge in " + std::to_string(o.max_iterations) + " steps";
  else if (!stable) out.status = Status::inaccurate, out.message = "the FE pairing still changed after " + std::to_string(o.max_rounds) + " rounds";
  // The modes of the last round, before and after.
  const std::vector<int> partner_before = fit.fe_partners(initial, /*banded=*/false);
  const Eigen::MatrixXd mac_b = compare::mac(initial.set.shapes, targets.shapes, weight);
  const Eigen::MatrixXd mac_a = compare::mac(s.set.shapes, targets.shapes, weight);
  for (std::size_t u = 0; u < inner.used.size(); ++u) {
    UsedMode um;
    const int target = inner.used[u];
    um.fe_mode = inner.target_number(target), um.fe_hz = inner.target_hz(target), um.weight = inner.mode_weight(static_cast<Eigen::Index>(u));
    for (std::size_t k = 0; k < partner_before.size(); ++k)
      if (partner_before[k] == target) um.lumped_before = initial.modes.n_rigid + static_cast<int>(k) + 1, um.before_hz = Fit::lumped_hz(initial, static_cast<int>(k));
    if (const int k = s.lumped_of[u]; k >= 0) um.lumped_after = s.modes.n_rigid + k + 1, um.after_hz = Fit::lumped_hz(s, k);
    const Eigen::Index t = targets.n_rigid + target;
    if (um.lumped_before) um.mac_before = mac_b(um.lumped_before - 1, t);
    if (um.lumped_after) um.mac_after = mac_a(um.lumped_after - 1, t);
    out.modes.push_back(um);
  }
  // The fitted factors, and `[effective]` with them.
  for (Eigen::Index p = 0; p < m; ++p) {
    UpdatedParameter& up = out.parameters[index[static_cast<std::size_t>(p)]];
    const double x = std::exp(s.y(p));
    up.factor *= x, up.after = up.before * x;
    if (s.y(p) <= lo(p) + 1e-9) up.fate = UpdatedParameter::Fate::on_lower_bound;
    if (s.y(p) >= hi(p) - 1e-9) up.fate = UpdatedParameter::Fate::on_upper_bound;
  }
  out.effective.origin = scene.effective.origin;
  for (const auto& up : out.parameters)
    if (up.factor != 1.0) out.effective.factors.emplace_back(up.key.path, up.factor);
  for (const auto& [key, factor] : scene.effective.factors)  // a factor on a key not fitted stays
    if (std::none_of(out.parameters.begin(), out.parameters.end(), [&](const auto& up) { return up.key.path == key; }))
      out.effective.factors.emplace_back(key, factor);
  out.system = std::move(s.system), out.lumped = std::move(s.modes);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

lumped::Scene updated_scene(lumped::Scene scene, const Update& update) {
  scene.effective = update.effective;
  return scene;
}

namespace {

/// The comparison of the scene against the FE modes that `gearvib compare --json` (or its
/// report's correlation.json) wrote, after checking that they are this scene's FE model: the
/// scene is meshed again (not solved) and its problem's fingerprint must be the file's.
Comparison comparison_from_json(const lumped::Scene& scene, const std::string& scene_path, const ComparisonOptions& co,
                                const std::string& path) {
  const auto fail = [&](const std::string& sentence) { throw io::InputError(path + ": " + sentence); };
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read the correlation JSON (--from)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    fail(std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("fe_fingerprint") || !j.contains("fe_modes"))
    fail("no fe_fingerprint and fe_modes: not the correlation JSON of `gearvib compare --json` (or written before it kept its FE modes)");
  Comparison run;
  run.scene_path = scene_path, run.scene = scene, run.options = co.correlation, run.lumped_options = co.lumped;
  const fem::MeshedScene meshed = fem::mesh_scene(scene, scene_path, co.progress ? co.progress : [](const std::string&) {});
  run.mesh_name = meshed.mesh_name;
  run.fe_fingerprint = fem::fingerprint(meshed.problem);
  if (j["fe_fingerprint"] != run.fe_fingerprint)
    fail("it was written for another FE model (fingerprint " + j["fe_fingerprint"].dump() + ", this scene's \"" + run.fe_fingerprint +
         "\"): the scene's geometry, materials, springs, mesh or FE options differ; run update without --from");
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  run.system = lumped::assemble(train);
  run.lumped = lumped::solve_modes(run.system, co.lumped);
  const lumped::System springs = lumped::assemble_springs(train);
  const auto& m = j["fe_modes"];
  try {
    const auto labels = m.at("coordinates").get<std::vector<std::string>>();
    if (labels.size() != springs.full_coordinates.size()) fail("its FE modes are on other coordinates than the scene's");
    for (std::size_t k = 0; k < labels.size(); ++k)
      if (labels[k] != springs.full_coordinates[k].label) fail("coordinate " + std::to_string(k + 1) + " is '" + labels[k] + "', the scene's '" + springs.full_coordinates[k].label + "'");
    fem::Solution& fe = run.fe;
    fe.coordinates = springs.full_coordinates;
    fe.n_rigid = m.at("n_rigid").get<int>();
    const auto& modes = m.at("modes");
    const auto n = static_cast<Eigen::Index>(modes.size());
    fe.frequencies_hz.resize(n), fe.fitted.resize(static_cast<Eigen::Index>(labels.size()), n), fe.body_rigidity.resize(1, n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& mode = modes[static_cast<std::size_t>(k)];
      fe.frequencies_hz(k) = mode.at("frequency_hz").get<double>();
      fe.body_rigidity(0, k) = mode.at("rigidity").get<double>();
      const auto shape = mode.at("shape").get<std::vector<double>>();
      if (shape.size() != labels.size()) fail("mode " + std::to_string(k + 1) + " has " + std::to_string(shape.size()) + " shape entries");
      fe.fitted.col(k) = Eigen::Map<const Eigen::VectorXd>(shape.data(), static_cast<Eigen::Index>(shape.size()));
    }
    run.fe_seconds = m.at("seconds").get<double>();
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("fe_modes: ") + e.what());
  }
  run.fe.eigenvalues = (2.0 * M_PI * run.fe.frequencies_hz.array()).square().matrix();
  run.fe.status = Status::success;
  if (run.lumped.status == Status::failed) return run;
  // The band × (1 + tolerance) must be reached by the modes the file holds.
  const Eigen::VectorXd flexible = run.lumped.frequencies_hz.tail(run.lumped.n_modes() - run.lumped.n_rigid);
  const double band = co.correlation.band_max_hz > 0.0 ? co.correlation.band_max_hz : (flexible.size() ? flexible.maxCoeff() : 0.0);
  const double target = band * (1.0 + co.correlation.tolerance);
  const double reach = run.fe.n_modes() > run.fe.n_rigid ? run.fe.frequencies_hz.maxCoeff() : 0.0;
  if (reach < target)
    fail("its FE modes reach " + io::format("%.0f", reach) + " Hz, short of " + io::format("%.0f", target) +
         " Hz (the band x (1 + tolerance)): run compare with this band, or update without --from");
  while (run.fe_modes_used < run.fe.n_modes() && run.fe.frequencies_hz(run.fe_modes_used) <= target) ++run.fe_modes_used;
  run.weight = springs.mass.asDiagonal();
  run.correlation = compare::correlate(lumped_mode_set(run.system, run.lumped, run.fe.coordinates), fe_mode_set(run.fe), run.weight,
                                       co.correlation);
  return run;
}

}  // namespace

UpdateRun update_model(const lumped::Scene& scene, const std::string& scene_path, const ComparisonOptions& co, UpdateOptions o,
                       const std::string& from_json) {
  if (scene.calibration)
    throw io::InputError(scene_path + ": the scene has [calibration]: update fits the paper's lumped model's stiffnesses, which the "
                         "calibration replaces; remove [calibration] from the scene");
  co.validate();
  o.cluster_gap = co.correlation.cluster_gap;
  o.validate();
  for (const auto& path : o.parameters) {  // before the FE solve
    try {
      (void)lumped::stiffness_key(scene, path);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(scene_path + ": --parameters: " + e.what());
    }
  }
  UpdateRun run;
  run.before = from_json.empty() ? compare_models(scene, scene_path, co) : comparison_from_json(scene, scene_path, co, from_json);
  const Comparison& c = run.before;
  if (!c.complete()) {
    run.update.status = Status::failed;
    run.update.message = c.lumped.status == Status::failed ? "the lumped solve failed: " + c.lumped.message
                                                           : "the FE solve failed: " + c.fe.message;
    return run;
  }
  // The FE modes the comparison uses (up to the band × (1 + tolerance)) and its band.
  compare::ModeSet fe = fe_mode_set(c.fe);
  const Eigen::Index used = c.fe_modes_used;
  fe.frequencies_hz = fe.frequencies_hz.head(used).eval();
  fe.shapes = fe.shapes.leftCols(used).eval();
  if (fe.rigidity.size()) fe.rigidity = fe.rigidity.head(used).eval();
  o.band_max_hz = c.correlation.band_max_hz;
  o.band_min_hz = c.correlation.band_min_hz;
  run.update = fit_parameters(scene, fe, c.fe.coordinates, c.weight, o);
  const auto t0 = std::chrono::steady_clock::now();
  // The same criteria as a compare of the updated scene: the user's band, or every mode.
  const compare::CorrelationOptions criteria = co.correlation;
  if (run.update.lumped.n_modes() > 0)
    run.after = compare::correlate(lumped_mode_set(run.update.system, run.update.lumped, c.fe.coordinates), fe_mode_set(c.fe),
                                   c.weight, criteria);
  const auto passing = [&](const compare::Correlation& corr) {
    std::vector<int> modes;
    for (const auto& p : corr.pairs)
      if (p.pass && p.fe >= 0) modes.push_back(p.fe + c.fe.n_rigid + 1);
    return modes;
  };
  const std::vector<int> now = passing(run.after);
  for (int mode : passing(c.correlation))
    if (std::find(now.begin(), now.end(), mode) == now.end()) run.regressed.push_back(mode);
  run.verdict_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

}  // namespace gearvib::studies
