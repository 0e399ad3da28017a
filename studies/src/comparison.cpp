#include "gearvib/studies/comparison.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/studies/mode_sets.hpp"

namespace gearvib::studies {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Flexible FE modes needed to reach `target_hz`, from the growth of the computed spectrum: the
/// count N(f) ~ f^p fitted on its upper half (p kept in [1, 3]), with a 10 % margin.
int modes_to_reach(const fem::Solution& fe, double target_hz) {
  const Eigen::VectorXd f = fe.frequencies_hz.tail(fe.n_modes() - fe.n_rigid);
  const int n = static_cast<int>(f.size());
  if (n < 4 || f(n - 1) <= 0.0) return 2 * std::max(n, 10);
  const int half = n / 2;
  double p = std::log(double(n) / half) / std::log(f(n - 1) / std::max(f(half - 1), 1e-300));
  if (!std::isfinite(p)) p = 3.0;
  p = std::clamp(p, 1.0, 3.0);
  return static_cast<int>(std::ceil(1.1 * n * std::pow(std::max(target_hz / f(n - 1), 1.0), p)));
}

/// The stiffness comparison of `component` in `direction`, nullptr when there is none.
const StiffnessComparison* stiffness_of(const Comparison& run, const Component& component, Direction direction) {
  for (const auto& k : run.stiffness)
    if (k.component == component && k.direction == direction) return &k;
  return nullptr;
}

/// The components a failed lumped mode loads (strain-energy shares of 5 % and more, at most 4)
/// and the differing assumption each points to: a bearing of a body on a quasi-rigid
/// counter-shaft points to that shaft (the springs an elastic shaft would be in series with);
/// a gear body that deforms in the FE points to its rigid-body assumption.
std::vector<Cause> failed_mode_causes(const Comparison& run, const lumped::GearTrain& train, const compare::PairResult& pair,
                                      int fe_mode, const DiagnosisOptions& diagnosis) {
  std::vector<Cause> causes;
  std::map<Component, const Assumption*> assumption_of;
  for (const auto& a : run.assumptions) assumption_of[a.component] = &a;
  // The differing assumption of `component`, as a phrase and as the component.
  const auto suspect = [&](Cause& c, const Component& component) {
    const auto it = assumption_of.find(component);
    if (it == assumption_of.end() || !it->second->differs) return;
    c.suspect = component.name + " (" + it->second->difference + ")";
    c.suspected = component;
  };
  using Kind = Component::Kind;
  for (const auto& e : strain_energy_shares(train, run.system, run.lumped, run.lumped.n_rigid + pair.lumped)) {
    if (e.share < 0.05 || causes.size() == 4) break;
    // A counter-shaft's own axial and torsional energy is the same kind in both models (EA/L and
    // GJ/L springs, or the solid's); a quasi-rigid shaft differs in bending and tilt only, which
    // its bodies' radial and tilt bearings carry instead.
    const bool shaft = e.component.kind == Kind::countershaft;
    Cause c{e.component, e.direction, e.share, "", std::nullopt, std::nullopt, ""};
    if (!shaft || e.direction == Direction::bending) suspect(c, e.component);
    if (shaft)
      if (const auto* k = stiffness_of(run, e.component, e.direction)) c.ratio = k->ratio;
    // A mesh whose discs, elastic between each body's mass and its teeth in the FE, take more
    // of k_m than the frequency tolerance (a stiffness off by 2T moves a frequency by about T).
    if (e.component.kind == Kind::mesh)
      if (const auto* k = stiffness_of(run, e.component, Direction::line_of_action);
          k && k->lumped && k->ratio < 1.0 - 2.0 * run.options.tolerance) {
        c.ratio = k->ratio;
        c.suspect = "the gear discs of " + e.component.name + " (rigid in the lumped model; in the FE elastic between each body's mass and its teeth, in series with k_m)";
        c.suspected = e.component;
        c.detail = "k_eff " + io::format("%.3g", k->fe) + " N/m is " + io::format("%.3g", k->ratio) + "x k_m = " +
                   io::format("%.3g", *k->lumped) + " N/m";
      }
    if (c.suspect.empty() && e.component.kind == Kind::bearings_of_body) {
      // The body and the counter-shaft it sits on (bodies 2i+1 and 2i+2 sit on shaft i; none for
      // the input pinion and the output gear).
      const auto b = static_cast<std::size_t>(e.component.index);
      const lumped::Body& body = train.bodies[b];
      const bool on_shaft = b >= 1 && b + 1 < train.bodies.size();
      const Component on = on_shaft ? countershaft_component(static_cast<int>((b - 1) / 2)) : Component{};
      if (on_shaft && e.direction != Direction::axial) suspect(c, on);
      // The FE shaft's stiffness in the direction this bearing carries, over the bearing's.
      const Direction direction = e.direction == Direction::radial ? Direction::bending : Direction::tilt;
      const StiffnessComparison* k = c.suspect.empty() ? nullptr : stiffness_of(run, on, direction);
      const double bearing = !k                                   ? 0.0
                             : e.direction == Direction::radial ? 0.5 * (body.bearing.y + body.bearing.z)
                                                                 : 0.5 * (body.bearing.tilt[0] + body.bearing.tilt[1]);
      if (bearing > 0.0) {
        c.ratio = k->fe / bearing;
        c.detail = on.name + "'s FE " + to_string(direction) + " stiffness " + io::format("%.3g", k->fe) +
                   (direction == Direction::bending ? " N/m" : " N m/rad") + " is " + io::format("%.2g", *c.ratio) + "x the " +
                   io::format("%.3g", bearing) + " of these bearings, in series";
      }
      if (c.suspect.empty()) suspect(c, bearings_component());
    }
    causes.push_back(c);
  }
  // A gear body that deforms in the FE partner (or nearest) mode.
  if (fe_mode >= 0)
    for (int r = 0; r < run.fe.body_rigidity.rows(); ++r) {
      const int g = run.fe.reference_group[static_cast<std::size_t>(r)];
      const double rigidity = run.fe.body_rigidity(r, fe_mode);
      if (run.fe.group_energy(g, fe_mode) < diagnosis.energy_share || rigidity >= diagnosis.rigidity) continue;
      // the reference nodes are the gear bodies in the lumped model's order (fem::Problem::references)
      const Component body = body_component(Component::Kind::gear_body, r, train.bodies[static_cast<std::size_t>(r)].name);
      causes.push_back({body, Direction::deformation, 0.0,
                        body.name + " (rigid in the lumped model; it deforms in the FE: " + io::percent(rigidity) +
                            " of its kinetic energy is rigid-body motion)",
                        body, std::nullopt, ""});
    }
  return causes;
}

/// What a component of an attribution stands for, as a phrase for the ranking.
std::string component_role(const Component& c) {
  switch (c.kind) {
    case Component::Kind::countershaft: return "the FE shaft's stiffness between its bodies";
    case Component::Kind::mesh: return "k_eff: the discs between each body's mass and its teeth, in series with k_m";
    case Component::Kind::hub_path: return "its disc between hub and mass, in series with the bearings and shaft on the hub";
    default: return "";
  }
}

/// The stiffness substitution that moves failed pair k most, when it moves it more than the
/// remainder (nullptr otherwise, or without an attribution).
const Component* measured_cause(const Comparison& run, std::size_t k) {
  if (k >= run.attribution.pairs.size() || k >= run.split.size()) return nullptr;
  const auto& a = run.attribution.pairs[k].stiffness;
  if (a.empty() || !(a.front().delta == a.front().delta)) return nullptr;
  // Without the calibrated model's partner (no remainder to weigh it against): when it carries
  // half of the mode's Δf.
  if (!run.split[k].known()) return a.front().delta / run.correlation.pairs[k].delta >= 0.5 ? &a.front().component : nullptr;
  return std::abs(a.front().delta) >= std::abs(run.split[k].remainder) ? &a.front().component : nullptr;
}

/// The next steps from the measured attribution: per component the failed modes whose largest
/// substitution it is, each shaft refinement that passes more modes, and the modes the
/// remainder carries (disc inertia and disc modes), ranked by the Δf each removes.
std::vector<NextStep> plan_next_steps(const Comparison& run, const lumped::GearTrain& train) {
  std::map<Component, NextStep> by_component;
  NextStep discs;
  discs.action = NextStep::Action::disc_modes;
  discs.component = Component{Component::Kind::gear_body, -1, ""};
  const int first_flexible = run.lumped.n_rigid + 1;
  for (std::size_t k = 0; k < run.correlation.pairs.size(); ++k) {
    const auto& p = run.correlation.pairs[k];
    if (p.pass || k >= run.attribution.pairs.size() || k >= run.split.size() || p.fe < 0) continue;
    const int mode = p.lumped + first_flexible;
    if (const Component* top = measured_cause(run, k)) {
      const ComponentDelta& d = run.attribution.pairs[k].stiffness.front();
      NextStep& step = by_component[*top];
      if (step.modes.empty()) {
        step.component = *top;
        step.ratio_min = step.ratio_max = d.ratio.value_or(0.0);
        if (top->kind == Component::Kind::hub_path) {
          const auto b = static_cast<std::size_t>(top->index);
          step.shaft_end = b >= 1 && b + 1 < train.bodies.size() && train.shafts[(b - 1) / 2].model == lumped::ShaftModel::timoshenko;
        }
        if (top->kind == Component::Kind::countershaft) {
          const auto i = static_cast<std::size_t>(top->index);
          step.lumped_length = train.shafts[i].length;
          step.free_span = step.lumped_length - 0.5 * (train.bodies[2 * i + 1].face_width + train.bodies[2 * i + 2].face_width);
        }
      }
      step.modes.push_back(mode);
      step.delta = std::max(step.delta, std::abs(d.delta));
      if (d.ratio) step.ratio_min = std::min(step.ratio_min, *d.ratio), step.ratio_max = std::max(step.ratio_max, *d.ratio);
      continue;
    }
    if (!run.split[k].known()) continue;
    discs.modes.push_back(mode);
    discs.delta = std::max(discs.delta, std::abs(run.split[k].remainder));
    for (const auto& c : run.causes[k])
      if (c.direction == Direction::deformation && discs.component.index < 0) discs.component = c.component;
  }
  std::vector<NextStep> steps;
  for (auto& [component, step] : by_component) steps.push_back(std::move(step));
  if (!discs.modes.empty()) steps.push_back(std::move(discs));
  int passed = 0;
  for (const auto& p : run.correlation.pairs) passed += p.pass;
  for (std::size_t r = 0; r < run.attribution.refinements.size(); ++r) {
    const ShaftRefinement& refinement = run.attribution.refinements[r];
    if (refinement.passed <= passed && refinement.finds_partner.empty()) continue;
    NextStep step;
    step.action = NextStep::Action::refine_shaft;
    step.component = refinement.component;
    step.elements = refinement.elements, step.passed = refinement.passed, step.passed_before = passed, step.judged = refinement.judged;
    step.finds_partners = !refinement.finds_partner.empty();
    for (std::size_t k = 0; k < run.correlation.pairs.size() && k < run.attribution.pairs.size(); ++k) {
      const auto& p = run.correlation.pairs[k];
      const bool gains = std::find(refinement.finds_partner.begin(), refinement.finds_partner.end(), p.lumped) != refinement.finds_partner.end();
      for (const auto& m : run.attribution.pairs[k].mass_distribution)
        if (m.component == refinement.component && m.delta == m.delta && !p.pass &&
            (gains || (!step.finds_partners && std::abs(m.delta) >= 0.5 * run.options.tolerance))) {
          step.delta = std::max(step.delta, std::abs(m.delta));
          step.modes.push_back(p.lumped + first_flexible);
        }
    }
    steps.push_back(std::move(step));
  }
  std::stable_sort(steps.begin(), steps.end(), [](const NextStep& a, const NextStep& b) { return a.delta > b.delta; });
  return steps;
}

/// The suspect of each failed mode, counted: a gear body the FE shows deforming, else the
/// specific differing assumption its causes' strain-energy shares load most (the bearings' rim
/// tie, present in every mode, only when no specific one carries 10 % of the energy).
std::vector<std::pair<std::string, int>> rank_suspects(const Comparison& run) {
  std::map<std::string, int> count;
  for (std::size_t k = 0; k < run.causes.size(); ++k) {
    const auto& causes = run.causes[k];
    if (k < run.correlation.pairs.size() && run.correlation.pairs[k].pass) continue;
    // A measured attribution decides: the substitution that moves the mode most, or what no
    // stiffness change reaches when the remainder is larger.
    if (const Component* top = measured_cause(run, k)) {
      ++count[top->name + " (" + component_role(*top) + ")"];
      continue;
    }
    if (!causes.empty() && k < run.split.size() && run.split[k].known()) {
      ++count["disc inertia and disc modes (the remainder, which no stiffness change reaches)"];
      continue;
    }
    // The rim tie of the bearings is there in every mode of a rim-coupled model: it is the suspect
    // of a mode only when no specific one (a quasi-rigid shaft, a deforming body) carries 10 %.
    std::map<std::string, double> weight, generic;
    for (const auto& c : causes) {
      if (!c.suspected) continue;
      // a deforming body once, whatever its rigidity in each mode
      const bool deforms = c.direction == Direction::deformation;
      const std::string key = deforms ? c.component.name + " (rigid in the lumped model; it deforms in the FE)" : c.suspect;
      const bool rim_tie = c.component.kind == Component::Kind::bearings_of_body && c.suspected->kind == Component::Kind::bearings;
      (rim_tie ? generic : weight)[key] += deforms ? 1.0 : c.strain_energy_share;
    }
    double specific = 0.0;
    for (const auto& [suspect, w] : weight) specific = std::max(specific, w);
    if (specific < 0.1) weight = generic.empty() ? weight : generic;
    if (weight.empty()) continue;
    const auto best = std::max_element(weight.begin(), weight.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    ++count[best->first];
  }
  if (!run.correlation.not_checked.empty())
    count["the FE solve stops at " + io::format("%.0f", run.correlation.reach_hz * (1.0 + run.options.tolerance)) +
          " Hz (the lumped modes above " + io::format("%.0f", run.correlation.reach_hz) + " Hz are not checked)"] =
        static_cast<int>(run.correlation.not_checked.size());
  std::vector<std::pair<std::string, int>> ranked(count.begin(), count.end());
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return ranked;
}

lumped::Scene without_calibration(lumped::Scene scene) {
  scene.calibration.reset();
  return scene;
}

/// Per mesh k_eff (k_m in series with its discs' compliance between each body's fitted motion
/// and the node its mesh acts on, fem::Solution::teeth_compliance) against k_m, and per disc its
/// stiffness between its fitted motion and its teeth along its line of action (rigid in the
/// lumped model).
void add_mesh_stiffness(Comparison& run, const lumped::GearTrain& train) {
  if (run.fe.teeth_compliance.size() != train.bodies.size()) return;
  for (std::size_t i = 0; i < train.meshes.size(); ++i) {
    double c = 0.0;
    for (std::size_t side = 0; side < 2; ++side) {
      const std::size_t b = 2 * i + side;
      const Eigen::Matrix<double, 6, 1> w = side == 0 ? train.meshes[i].coupling.head<6>() : train.meshes[i].coupling.tail<6>();
      const double c_b = w.dot(run.fe.teeth_compliance[b] * w);
      c += c_b;
      if (c_b > 0.0)
        run.stiffness.push_back({body_component(Component::Kind::gear_disc, static_cast<int>(b), train.bodies[b].name),
                                 Direction::body_to_teeth, std::nullopt, 1.0 / c_b, 0.0});
    }
    const double k_m = train.meshes[i].stiffness, k_eff = 1.0 / (1.0 / k_m + c);
    run.stiffness.push_back({mesh_component(static_cast<int>(i)), Direction::line_of_action, k_m, k_eff, k_eff / k_m});
    run.mesh_disc_compliance.push_back(1.0 / k_eff - 1.0 / k_m);
  }
}

/// The least body_rigidity over the gear bodies of FE mode `mode` (all modes, rigid included).
double least_rigidity(const fem::Solution& fe, int mode) {
  return fe.body_rigidity.rows() ? fe.body_rigidity.col(mode).minCoeff() : 1.0;
}

/// The FE-calibrated lumped model: solved, correlated with the FE in the paper's band, judged on
/// the modes whose FE partner keeps its discs rigid, and each paper mode's Δf split at it.
void calibrate(Comparison& run, const compare::ModeSet& paper, const compare::ModeSet& fe,
               const compare::CorrelationOptions& options, const ComparisonOptions& o) {
  CalibratedModel& cal = run.calibrated;
  cal.rigidity_floor = o.calibrated_rigidity;
  const std::string origin = "gearvib compare " + run.scene_path + ": " + run.mesh_name + ", P" + std::to_string(run.fe.order) +
                             ", coupling " + lumped::to_string(run.scene.fem.coupling_surface);
  if (run.fe.calibrated_structure.size() == 0) {
    cal.summary = "no calibrated model: the FE solve has no condensed stiffness on the bodies' fitted motions";
    return;
  }
  cal.calibration = make_calibration(run.fe, lumped::make_gear_train(without_calibration(run.scene)), origin);
  lumped::Scene scene = without_calibration(run.scene);
  scene.calibration = std::make_shared<const lumped::Calibration>(cal.calibration);
  cal.system = lumped::assemble(lumped::make_gear_train(scene));
  cal.modes = lumped::solve_modes(cal.system, o.lumped);
  if (cal.modes.status == Status::failed) {
    cal.summary = "the calibrated lumped solve failed: " + cal.modes.message;
    return;
  }
  const compare::ModeSet cal_set = lumped_mode_set(cal.system, cal.modes, run.fe.coordinates);
  cal.correlation = compare::correlate(cal_set, fe, run.weight, options);
  // Paper ↔ calibrated by shape, for the split: followed as the attribution follows a mode
  // through one substitution (all of them together are the calibrated model).
  const compare::ModePairing match = compare::pair_modes(paper, cal_set, run.weight, following(options.cluster_gap));
  std::vector<int> paper_of(static_cast<std::size_t>(cal_set.frequencies_hz.size()), -1);
  for (std::size_t j = 0; j < match.partner.size(); ++j)
    if (match.partner[j] >= 0) paper_of[static_cast<std::size_t>(match.partner[j])] = static_cast<int>(j);
  const auto split = [&](int paper_mode, int cal_mode, int fe_mode) {
    DeltaSplit d;
    d.paper_mode = paper_mode, d.calibrated_mode = cal_mode;
    if (paper_mode < 0 || cal_mode < 0 || fe_mode < 0) return d;
    const double f_paper = paper.frequencies_hz(paper.n_rigid + paper_mode), f_cal = cal_set.frequencies_hz(cal_set.n_rigid + cal_mode),
                 f_fe = fe.frequencies_hz(fe.n_rigid + fe_mode);
    d.stiffness = (f_paper - f_cal) / f_fe;
    d.remainder = (f_cal - f_fe) / f_fe;
    return d;
  };
  for (const auto& p : run.correlation.pairs)
    run.split.push_back(split(p.lumped, match.partner[static_cast<std::size_t>(p.lumped)], p.fe));
  // The calibrated verdict: the modes whose FE partner (or nearest mode) keeps its discs rigid.
  const auto& c = cal.correlation;
  bool judged_pass = c.rigid_counts_agree && c.not_checked.empty();
  int judged = 0, passed = 0;
  std::vector<int> left_out;
  for (const auto& p : c.pairs) {
    cal.split.push_back(split(paper_of[static_cast<std::size_t>(p.lumped)], p.lumped, p.fe));
    const int j = p.nearest_fe;
    const double rigidity = j >= 0 ? least_rigidity(run.fe, run.fe.n_rigid + j) : std::numeric_limits<double>::quiet_NaN();
    cal.partner_rigidity.push_back(rigidity);
    const bool in = !(rigidity < o.calibrated_rigidity);
    cal.judged.push_back(in);
    if (!in) {
      left_out.push_back(p.lumped + cal.modes.n_rigid + 1);
      continue;
    }
    ++judged;
    passed += p.pass;
    judged_pass = judged_pass && p.pass;
    cal.band_max_hz = std::max(cal.band_max_hz, p.lumped_hz);
  }
  cal.pass = judged_pass && judged > 0;
  cal.summary = std::string(cal.pass ? "PASS" : "FAIL") + ": " + std::to_string(passed) + " of " + std::to_string(judged) +
                " calibrated lumped modes up to " + io::format("%.0f", cal.band_max_hz) +
                " Hz paired within the tolerance (the modes whose FE partner keeps every gear body >= " +
                io::percent(o.calibrated_rigidity) + " rigid)";
  if (!c.not_checked.empty()) cal.summary += "; " + std::to_string(c.not_checked.size()) + " not checked";
  if (!left_out.empty()) {
    std::string list;
    for (int m : left_out) list += (list.empty() ? "" : ", ") + std::to_string(m);
    cal.summary += "; left out, their FE partner's discs deform: mode" + std::string(left_out.size() > 1 ? "s " : " ") + list;
  }
}

/// A Timoshenko counter-shaft whose refinement moves a mode of the band by more than half the
/// tolerance holds its mass at fewer stations than its bending needs: its assumption says so.
void note_coarse_shafts(Comparison& run, double tolerance) {
  for (const ShaftRefinement& r : run.attribution.refinements) {
    double largest = 0.0;
    int mode = -1;
    for (std::size_t k = 0; k < run.attribution.pairs.size() && k < run.correlation.pairs.size(); ++k)
      for (const auto& m : run.attribution.pairs[k].mass_distribution)
        if (m.component == r.component && m.delta == m.delta && std::abs(m.delta) > largest)
          largest = std::abs(m.delta), mode = run.correlation.pairs[k].lumped + run.lumped.n_rigid + 1;
    if (largest <= 0.5 * tolerance) continue;
    for (auto& a : run.assumptions)
      if (a.component == r.component) {
        const int stations = run.scene.countershafts[static_cast<std::size_t>(r.component.index)].elements + 1;
        a.differs = true;
        a.difference = "its mass at " + std::to_string(stations) + " stations, fewer than its bending needs: refined to " +
                       std::to_string(r.elements) + " elements it moves mode " + std::to_string(mode) + " by " + io::format("%.1f %%", 100.0 * largest);
        a.lumped += " (" + a.difference + ")";
      }
  }
}

/// Pair k's attribution as a phrase: the components that move its frequency most, each with its
/// FE / lumped stiffness along the mode, the interaction and the remainder.
std::string attribution_phrase(const Comparison& run, std::size_t k) {
  const ModeAttribution& a = run.attribution.pairs[k];
  if (a.stiffness.empty() || k >= run.split.size() || !run.split[k].known()) return "";
  const auto pct = [](double v) { return io::format("%+.1f %%", 100.0 * v); };
  std::string s;
  int said = 0;
  for (const auto& d : a.stiffness) {
    if (!(d.delta == d.delta) || (said >= 1 && std::abs(d.delta) < 0.001) || said == 4) continue;
    s += (said++ ? ", " : "") + d.component.name + " " + pct(d.delta) + " (FE/lumped " +
         (d.ratio ? io::format("%.3g", *d.ratio) : std::string("rigid in the lumped model")) + " along the mode)";
  }
  s = "delta f " + pct(run.correlation.pairs[k].delta) + " measured by substituting each FE component alone into the lumped model: " +
      s + "; interaction " + pct(a.interaction) + "; remainder " + pct(run.split[k].remainder) + " (disc inertia and disc modes)";
  for (const auto& m : a.mass_distribution)
    if (m.delta == m.delta && std::abs(m.delta) >= 0.001)
      s += "; " + m.component.name + " refined to " + std::to_string(m.elements) + " elements (its mass at more stations) " + pct(m.delta);
  return s;
}

}  // namespace

void ComparisonOptions::validate() const {
  const auto& c = correlation;
  io::require(c.mac_floor >= 0.0 && c.mac_floor <= 1.0, "CorrelationOptions", "mac_floor", io::format_number(c.mac_floor),
              "must lie in [0, 1]");
  io::require(c.tolerance > 0.0 && c.tolerance < 1.0, "CorrelationOptions", "tolerance", io::format_number(c.tolerance),
              "must lie in (0, 1): a fraction of f_FE (0.03 is the paper's +/-3 %)");
  io::require(c.cluster_gap >= 0.0 && c.cluster_gap < 1.0, "CorrelationOptions", "cluster_gap",
              io::format_number(c.cluster_gap), "must lie in [0, 1)");
  io::require(c.min_rigidity >= 0.0 && c.min_rigidity <= 1.0, "CorrelationOptions", "min_rigidity", io::format_number(c.min_rigidity),
              "must lie in [0, 1]");
  io::require(c.band_max_hz >= 0.0, "CorrelationOptions", "band_max_hz", io::format_number(c.band_max_hz),
              "must be >= 0 Hz (0: what the FE modes cover)");
  io::require(c.band_min_hz >= 0.0 && (c.band_max_hz == 0.0 || c.band_min_hz < c.band_max_hz), "CorrelationOptions",
              "band_min_hz", io::format_number(c.band_min_hz), "must be >= 0 Hz and below the band's upper end");
  lumped.validate();
  fe.validate();
  diagnosis.validate();
  io::require(fe_modes >= 0, "ComparisonOptions", "fe_modes", std::to_string(fe_modes), "must be >= 0 (0: sized to the band)");
  io::require(max_auto_modes >= 1, "ComparisonOptions", "max_auto_modes", std::to_string(max_auto_modes), "must be >= 1");
  io::require(max_solves >= 1, "ComparisonOptions", "max_solves", std::to_string(max_solves), "must be >= 1");
  io::require(calibrated_rigidity >= 0.0 && calibrated_rigidity <= 1.0, "ComparisonOptions", "calibrated_rigidity",
              io::format_number(calibrated_rigidity), "must lie in [0, 1]");
}

Comparison compare_models(const lumped::Scene& scene, const std::string& scene_path, const ComparisonOptions& o) {
  o.validate();
  const auto progress = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  Comparison run;
  run.scene_path = scene_path;
  run.scene = scene;
  run.options = o.correlation;
  run.lumped_options = o.lumped;
  // ---- the lumped model
  auto t0 = std::chrono::steady_clock::now();
  const lumped::GearTrain train = lumped::make_gear_train(scene);
  run.system = lumped::assemble(train);
  run.lumped = lumped::solve_modes(run.system, o.lumped);
  run.lumped_seconds = seconds_since(t0);
  if (run.lumped.status == Status::failed) return run;
  progress("lumped model: " + std::to_string(run.system.n_dofs()) + " coordinates, " +
           std::to_string(run.lumped.n_modes()) + " modes");

  // ---- the FE model
  t0 = std::chrono::steady_clock::now();
  fem::MeshedScene meshed = fem::mesh_scene(scene, scene_path, progress);
  for (const auto& w : meshed.warnings) progress("warning: " + w);
  const double mesh_peak_mb = meshed.mesh_peak_mb;
  const double mesh_seconds = meshed.mesh_seconds;
  run.mesh_name = meshed.mesh_name;
  const fem::Problem& problem = meshed.problem;
  run.fe_fingerprint = fem::fingerprint(problem);
  // The band and the FE modes it needs: every lumped flexible mode up to band_max_hz, reached
  // when the highest FE mode is at band × (1 + tolerance).
  const Eigen::VectorXd lumped_flexible = run.lumped.frequencies_hz.tail(run.lumped.n_modes() - run.lumped.n_rigid);
  const double band = o.correlation.band_max_hz > 0.0 ? o.correlation.band_max_hz
                                                      : (lumped_flexible.size() ? lumped_flexible.maxCoeff() : 0.0);
  const double target = band * (1.0 + o.correlation.tolerance);
  const int in_band = static_cast<int>((lumped_flexible.array() <= band).count());
  run.fe_capped = o.fe_modes > 0;
  // The automatic request: the band's lumped modes and a third more for the FE's own (disc and
  // shaft modes the lumped model lacks), at least 5; solved again, sized by the spectrum's
  // growth, when that falls short. Not [fem] modes: modes far above the band are not computed.
  int request = run.fe_capped ? o.fe_modes : std::min(in_band + std::max(5, (in_band + 2) / 3), o.max_auto_modes);
  fem::SolveOptions so = o.fe;
  so.condense = true;
  so.progress = [&](const std::string& line) { progress("fem: " + line); };
  for (int attempt = 1;; ++attempt) {
    so.modes = request;
    run.fe_requests.push_back(request);
    run.fe = fem::solve(problem, so);
    if (run.fe.status == Status::failed) break;
    const double reach = run.fe.n_modes() > run.fe.n_rigid ? run.fe.frequencies_hz.maxCoeff() : 0.0;
    if (reach >= target) break;
    run.fe_modes_needed = modes_to_reach(run.fe, target);
    const bool more = !run.fe_capped && attempt < o.max_solves && request < o.max_auto_modes &&
                      run.fe.n_modes() - run.fe.n_rigid >= request;  // fewer converged: the mesh has no more
    if (!more) break;
    request = std::min({std::max(run.fe_modes_needed, request + 10), o.max_auto_modes, 4 * request});
    progress("fem: the FE modes reach " + io::format("%.0f", reach) + " Hz, short of " + io::format("%.0f", target) +
             " Hz (the band x (1 + tolerance)): solving again for " + std::to_string(request) + " modes");
  }
  run.fe.costs.insert(run.fe.costs.begin(), fem::StageCost{"mesh", mesh_seconds, mesh_peak_mb});
  run.fe_modes_used = 0;
  while (run.fe_modes_used < run.fe.n_modes() && run.fe.frequencies_hz(run.fe_modes_used) <= target) ++run.fe_modes_used;
  run.fe_seconds = seconds_since(t0);
  run.assumptions = model_assumptions(scene);
  if (run.fe.status == Status::failed) return run;

  // ---- common coordinates: the FE model's (the lumped full coordinates without inner shaft nodes)
  const compare::ModeSet lumped_set = lumped_mode_set(run.system, run.lumped, run.fe.coordinates);
  const compare::ModeSet fe_set = fe_mode_set(run.fe);
  run.weight = lumped::assemble_springs(train).mass.asDiagonal();
  const lumped::GearTrain plain = run.scene.calibration ? lumped::make_gear_train(without_calibration(scene)) : train;
  t0 = std::chrono::steady_clock::now();
  run.calibrated.solids = solid_stiffness(run.fe, plain);
  run.stiffness = shaft_stiffness(plain, run.calibrated.solids.structure, run.fe.coordinates);
  add_mesh_stiffness(run, plain);
  for (auto& k : bearing_path_stiffness(plain, run.fe)) run.stiffness.push_back(std::move(k));
  const double solids_seconds = seconds_since(t0);
  compare::CorrelationOptions calibrated_options = o.correlation;
  calibrated_options.band_max_hz = band;
  run.correlation = compare::correlate(lumped_set, fe_set, run.weight, o.correlation);
  t0 = std::chrono::steady_clock::now();
  calibrate(run, lumped_set, fe_set, calibrated_options, o);
  run.calibrated.seconds = solids_seconds + seconds_since(t0);
  progress("calibrated lumped model: " + run.calibrated.summary);
  if (!scene.calibration && run.calibrated.modes.status != Status::failed && !run.calibrated.calibration.coordinates.empty()) {
    t0 = std::chrono::steady_clock::now();
    std::vector<double> delta_stiffness;
    for (const auto& d : run.split) delta_stiffness.push_back(d.stiffness);
    AttributionInput in;
    in.train = &train, in.system = &run.system, in.modes = &run.lumped, in.fe = &run.fe;
    in.solids = &run.calibrated.solids.structure, in.calibration = &run.calibrated.calibration;
    in.correlation = &run.correlation, in.weight = &run.weight, in.options = o.lumped, in.criteria = calibrated_options;
    run.attribution = attribute(in, delta_stiffness);
    note_coarse_shafts(run, o.correlation.tolerance);
    progress("attribution: " + std::to_string(run.attribution.substitutions.size()) + " substitutions, " +
             std::to_string(run.attribution.solves) + " lumped solves, " + io::format("%.2f s", seconds_since(t0)));
  }
  for (auto& pair : run.correlation.pairs) {
    run.causes.emplace_back();
    if (pair.pass) continue;
    const int j = pair.nearest_fe;
    if (j < 0) continue;
    run.causes.back() = failed_mode_causes(run, train, pair, run.fe.n_rigid + j, o.diagnosis);
    std::string loads, suspects;
    std::vector<std::string> said;  // each suspect once
    for (const auto& c : run.causes.back()) {
      if (c.strain_energy_share > 0.0)
        loads += (loads.empty() ? "" : ", ") + c.component.name + " " + to_string(c.direction) + " " + io::percent(c.strain_energy_share);
      const std::string text = c.suspect + (c.detail.empty() ? "" : "; " + c.detail);
      if (c.suspected && std::find(said.begin(), said.end(), text) == said.end()) {
        said.push_back(text);
        suspects += (suspects.empty() ? "" : "; ") + text;
      }
    }
    const std::size_t k = static_cast<std::size_t>(&pair - run.correlation.pairs.data());
    const std::string measured = k < run.attribution.pairs.size() ? attribution_phrase(run, k) : "";
    pair.reason += "; lumped strain energy: " + loads + (measured.empty() ? "" : "; " + measured) +
                   (suspects.empty() ? "" : "; the models differ in kind there: " + suspects) +
                   "; " + where_shapes_differ(lumped_set.shapes.col(lumped_set.n_rigid + pair.lumped),
                                              fe_set.shapes.col(fe_set.n_rigid + j), run.weight, run.fe.coordinates) +
                   "; FE mode " + std::to_string(j + 1 + run.fe.n_rigid) + ": " +
                   explain_fe_mode(run.fe, run.fe.n_rigid + j, o.diagnosis, &scene);
  }
  run.cause_ranking = rank_suspects(run);
  run.next_steps = plan_next_steps(run, train);
  for (int j : run.correlation.unpaired_fe)
    run.unpaired_why.push_back(explain_fe_mode(run.fe, run.fe.n_rigid + j, o.diagnosis, &scene));
  return run;
}

}  // namespace gearvib::studies
