#include "gearvib/lumped/sweep.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "gearvib/compare/assignment.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/compare/mac.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene_path.hpp"
#include "gearvib/lumped/system.hpp"
#include "rank_one.hpp"
#include "receptance_kernel.hpp"

#include <nlohmann/json.hpp>

namespace gearvib::lumped {

using io::format_number;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// A parsed measure.
struct Measure {
  enum Kind { frequencies, peak, peak_force, power, total_power } kind;
  int output = -1;  // index into the response outputs (peak), or the δ output (power)
  int mesh = -1;
};

int mesh_number(const std::string& text, int n, const std::string& measure) {
  try {
    std::size_t used = 0;
    const int i = std::stoi(text, &used);
    if (used == text.size() && i >= 1 && i <= n) return i - 1;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("measure '" + measure + "': the mesh must be 1.." + std::to_string(n));
}

}  // namespace

std::vector<double> parse_range(const std::string& text) {
  const auto a = text.find(':');
  const auto b = a == std::string::npos ? std::string::npos : text.find(':', a + 1);
  double from = 0.0, to = 0.0, step = 0.0;
  try {
    if (a == std::string::npos) {
      from = to = std::stod(text);
      step = 1.0;
    } else {
      if (b == std::string::npos) throw std::invalid_argument("");
      from = std::stod(text.substr(0, a));
      to = std::stod(text.substr(a + 1, b - a - 1));
      step = std::stod(text.substr(b + 1));
    }
  } catch (const std::exception&) {
    throw std::invalid_argument("'" + text + "': expected FROM:TO:STEP (or one value)");
  }
  if (!std::isfinite(from) || !std::isfinite(to) || !std::isfinite(step) || step == 0.0 || (to - from) * step < 0.0)
    throw std::invalid_argument("'" + text + "': the step must be non-zero and point from FROM to TO");
  const double count = std::floor((to - from) / step + 1e-9) + 1.0;
  if (count > 1e7) throw std::invalid_argument("'" + text + "': more than 10^7 values");
  std::vector<double> values;
  for (long k = 0; k < static_cast<long>(count); ++k) values.push_back(from + k * step);
  return values;
}

namespace {

/// What every point of a sweep shares: the parameters' keys, the base model and its modes, the
/// measures with the response outputs they read, the columns and the band.
struct SweepPlan {
  std::vector<SceneKey> keys;
  ChangeKind kind = ChangeKind::forcing;  ///< the deepest change a parameter makes
  Scene scene0;
  GearTrain train0;
  System system0;
  ModalOptions modal_options;
  ModalResult modes0;
  std::vector<Measure> measures;
  std::vector<Output> outputs;
  std::vector<std::string> columns;
  std::vector<int> delta_of;  ///< one δ output per mesh, shared by the measures (−1 none)
  int n_freq = 0;
  bool need_response = false, track = false;
  Eigen::VectorXd band;
  double zeta = 0.0;
  std::vector<ErrorComponent> components0;  ///< the scene as given's, with response measures
  Eigen::MatrixXd base_stiffness;  ///< K without the meshes, when only the meshes change
  /// The one mesh whose spring the inner parameter moves, when the points' modes come by
  /// rank-one updates of the modes without it (−1: every point is solved densely).
  int update_mesh = -1;
};

/// The mesh whose coupling or stiffness differs between two trains when exactly one does, else −1.
int only_changed_mesh(const GearTrain& a, const GearTrain& b) {
  int changed = -1;
  for (int i = 0; i < a.n_meshes(); ++i) {
    if (a.meshes[i].coupling == b.meshes[i].coupling && a.meshes[i].stiffness == b.meshes[i].stiffness) continue;
    if (changed >= 0) return -1;
    changed = i;
  }
  return changed;
}

/// The mesh the inner parameter moves, from its first two values (−1 when it moves none or
/// several, or the points cannot be built). Every point checks again that the others stay.
int inner_parameter_mesh(const SweepPlan& plan, const SweepOptions& o) {
  const SweepParameter& inner = o.parameters.back();
  if (inner.values.size() < 2) return -1;
  try {
    Scene a = plan.scene0;
    if (o.parameters.size() > 1) plan.keys[0].set(a, o.parameters[0].values[0]);
    Scene b = a;
    plan.keys.back().set(a, inner.values[0]);
    plan.keys.back().set(b, inner.values[1]);
    if (first_validation_issue(a) || first_validation_issue(b)) return -1;
    return only_changed_mesh(make_gear_train(a), make_gear_train(b));
  } catch (const std::exception&) {
    return -1;
  }
}

/// A worker's start for rank-one updates: the modes without the updated mesh's spring, and the
/// other meshes' springs they hold.
struct UpdateBase {
  bool valid = false;
  std::vector<Eigen::Matrix<double, 12, 1>> coupling;
  std::vector<double> stiffness;
  SpectralBase spectral;
};

/// The point's modes (ω², frequencies, rigid count; no shapes) and the probes' projections on
/// its flexible shapes, by a rank-one update of `base` (rebuilt when a mesh other than the
/// updated one moved). `system` holds the point's mesh springs (set_mesh_springs()). False when
/// the result could differ from a dense solve's: LAPACK failed, the rigid-body count is not the
/// scene's, or a flexible mode keeps fewer digits than solve_modes() accepts in double
/// precision; the caller then solves densely.
bool updated_modes(const SweepPlan& plan, System& system, const GearTrain& train, const Eigen::MatrixXd& probes,
                   UpdateBase& base, ModalResult& modes, Eigen::MatrixXd& projections) {
  const int m = plan.update_mesh;
  bool same = base.valid;
  for (int i = 0; same && i < train.n_meshes(); ++i)
    same = i == m || (train.meshes[i].coupling == base.coupling[i] && train.meshes[i].stiffness == base.stiffness[i]);
  if (!same) {
    set_meshes(system, plan.base_stiffness, train, m);
    base.spectral = spectral_base(system.stiffness, system.mass);
    base.valid = base.spectral.ok;
    base.coupling = system.mesh_coupling;
    base.stiffness = system.mesh_stiffness;
    if (!base.valid) return false;
  }
  const Eigen::VectorXd v = system.expansion.transpose() * full_mesh_vector(system, m);
  thread_local RankOneModes update;
  if (!rank_one_modes(base.spectral, system.mesh_stiffness[m], v, probes, update)) return false;
  // solve_modes()'s decisions on the same eigenvalues (ModalOptions, check_null_space off)
  const Eigen::VectorXd& lambda = update.eigenvalues;
  const int n = static_cast<int>(lambda.size());
  const double eps = std::numeric_limits<double>::epsilon();
  const double top = std::max(lambda.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  const double error = n * eps * top;
  int n_rigid = 0;
  while (n_rigid < n && lambda(n_rigid) <= 10.0 * error) ++n_rigid;
  if (n_rigid != plan.modes0.n_rigid || lambda(0) < -10.0 * n * eps * top) return false;
  const double digits_floor = plan.modal_options.extended_precision ? plan.modal_options.fallback_digits : 0.0;
  if (n_rigid < n && std::clamp(-std::log10(0.5 * error / lambda(n_rigid)), 0.0, 15.9) < digits_floor) return false;
  modes = ModalResult();
  modes.eigenvalues = lambda;
  modes.n_rigid = n_rigid;
  modes.frequencies_hz = Eigen::VectorXd::Zero(n);
  for (int r = n_rigid; r < n; ++r) modes.frequencies_hz(r) = std::sqrt(std::max(lambda(r), 0.0)) / (2.0 * M_PI);
  projections = update.projections.bottomRows(n - n_rigid);
  return true;
}

/// The measures of `o` as SweepPlan::measures, outputs and columns.
void plan_measures(const SweepOptions& o, SweepPlan& plan) {
  const int n = plan.scene0.n_meshes();
  plan.delta_of.assign(static_cast<std::size_t>(n), -1);
  auto delta_output = [&](int mesh) {
    if (plan.delta_of[mesh] < 0) {
      plan.outputs.push_back(parse_output(plan.system0, "delta:" + std::to_string(mesh + 1)));
      plan.delta_of[mesh] = static_cast<int>(plan.outputs.size()) - 1;
    }
    return plan.delta_of[mesh];
  };
  for (const auto& spec : o.measures) {
    if (spec == "frequencies") {
      const int flexible = plan.modes0.n_modes() - plan.modes0.n_rigid;
      plan.n_freq = o.n_frequencies > 0 ? std::min(o.n_frequencies, flexible) : flexible;
      plan.measures.push_back({Measure::frequencies});
      for (int k = 0; k < plan.n_freq; ++k) plan.columns.push_back("f" + std::to_string(k + 1) + "_hz");
      plan.track = o.parameters.size() == 1;
    } else if (spec.rfind("peak_force:", 0) == 0) {
      // F_m,i = k_m,i δ_i: the peak force comes from the same δ output as the power.
      const int mesh = mesh_number(spec.substr(11), n, spec);
      plan.measures.push_back({Measure::peak_force, delta_output(mesh), mesh});
      plan.columns.push_back("peak_force_" + std::to_string(mesh + 1) + "_n");
      plan.need_response = true;
    } else if (spec.rfind("power:", 0) == 0) {
      const int mesh = mesh_number(spec.substr(6), n, spec);
      plan.measures.push_back({Measure::power, delta_output(mesh), mesh});
      plan.columns.push_back("power_" + std::to_string(mesh + 1) + "_w");
      plan.need_response = true;
    } else if (spec == "power") {
      for (int i = 0; i < n; ++i) delta_output(i);
      plan.measures.push_back({Measure::total_power, -1, -1});
      plan.columns.push_back("power_total_w");
      plan.need_response = true;
    } else if (spec.rfind("peak:", 0) == 0) {
      plan.outputs.push_back(parse_output(plan.system0, spec.substr(5)));
      plan.measures.push_back({Measure::peak, static_cast<int>(plan.outputs.size()) - 1, -1});
      plan.columns.push_back("peak_" + spec.substr(5) + "_" + plan.outputs.back().unit);
      plan.need_response = true;
    } else {
      throw std::invalid_argument("measure '" + spec + "': expected frequencies, peak_force:I, power:I, power or peak:OUTPUT");
    }
  }
}

/// The options checked and everything the points share.
SweepPlan plan_sweep(const Scene& base, const SweepOptions& o) {
  if (o.parameters.empty() || o.parameters.size() > 2)
    throw io::InputError("SweepOptions::parameters: a sweep takes one or two parameters", "SweepOptions::parameters");
  if (o.measures.empty())
    throw io::InputError("SweepOptions::measures: a sweep needs at least one measure", "SweepOptions::measures");
  SweepPlan plan;
  for (const auto& p : o.parameters) {
    if (p.values.empty()) throw std::invalid_argument(p.path + ": no values");
    plan.keys.push_back(scene_key(base, p.path));
    plan.kind = std::max(plan.kind, plan.keys.back().kind);
  }
  plan.scene0 = o.unit_error ? with_unit_errors(base) : base;
  plan.train0 = make_gear_train(plan.scene0);
  plan.system0 = assemble(plan.train0);
  for (const auto& p : o.parameters) plan.columns.push_back(p.path);
  plan.modal_options.diagnostics = false;
  plan.modal_options.check_null_space = false;
  plan.modes0 = solve_modes(plan.system0, plan.modal_options);
  plan_measures(o, plan);
  if (plan.need_response) {
    if (!(o.band_from > 0.0) || !(o.band_to > o.band_from) || !(o.band_step > 0.0))
      throw std::invalid_argument("band " + format_number(o.band_from) + ":" + format_number(o.band_to) +
                                  " step " + format_number(o.band_step) + ": need 0 < from < to and step > 0");
    const int count = static_cast<int>(std::floor((o.band_to - o.band_from) / o.band_step + 1e-9)) + 1;
    plan.band = Eigen::VectorXd::LinSpaced(count, o.band_from, o.band_from + (count - 1) * o.band_step);
    plan.zeta = o.damping.value_or(base.modal_ratio.value_or(-1.0));
    if (!(plan.zeta >= 0.0 && plan.zeta < 1.0))
      throw io::InputError("SweepOptions::damping: response measures need [damping] modal_ratio in the scene or a damping ratio",
                           "SweepOptions::damping");
    plan.components0 = error_components(plan.scene0, o.axis, o.excite, o.harmonics, o.unit_error);
    if (plan.components0.empty())
      throw io::InputError("SweepOptions::unit_error: no transmission error to excite with: add [[mesh.transmission_error]] "
                           "or excite with unit errors", "SweepOptions::unit_error");
  }
  if (plan.kind == ChangeKind::meshes) plan.base_stiffness = stiffness_without_meshes(plan.train0);
  if (plan.kind == ChangeKind::meshes && o.rank_one_updates && o.method == ResponseMethod::modal && !plan.track)
    plan.update_mesh = inner_parameter_mesh(plan, o);
  return plan;
}

/// The measures of one point into `row` from its columns on: its modes, the response's squared
/// magnitudes (outputs × band) and, for 1-D frequencies, the shapes tracked from the point before.
template <typename Row>
void reduce_measures(const SweepPlan& plan, const System& system, const ModalResult& modes, const SquaredMagnitudes& squared,
                     bool sequential_tracking, Eigen::MatrixXd& tracked, Row& row, int column) {
  for (const Measure& m : plan.measures) {
    switch (m.kind) {
      case Measure::frequencies: {
        const int first = modes.n_rigid;
        const int flexible = modes.n_modes() - first;
        std::vector<int> order(std::min(plan.n_freq, flexible));
        for (std::size_t k = 0; k < order.size(); ++k) order[k] = first + static_cast<int>(k);
        if (sequential_tracking && tracked.cols() > 0 && flexible >= tracked.cols()) {
          const Eigen::MatrixXd current = modes.shapes.middleCols(first, flexible);
          const Eigen::MatrixXd mac = compare::mac(tracked, current, Eigen::MatrixXd(system.mass.asDiagonal()));
          const auto assignment = compare::min_cost_assignment(Eigen::MatrixXd::Ones(mac.rows(), mac.cols()) - mac);
          for (std::size_t k = 0; k < order.size(); ++k) order[k] = first + assignment[k];
        }
        if (sequential_tracking) {
          tracked.resize(system.n_dofs(), static_cast<Eigen::Index>(order.size()));
          for (std::size_t k = 0; k < order.size(); ++k) tracked.col(static_cast<Eigen::Index>(k)) = modes.shapes.col(order[k]);
        }
        for (std::size_t k = 0; k < order.size(); ++k) row(column + static_cast<int>(k)) = modes.frequencies_hz(order[k]);
        column += plan.n_freq;
        break;
      }
      case Measure::peak: row(column++) = std::sqrt(squared.row(m.output).maxCoeff()); break;
      case Measure::peak_force:
        row(column++) = system.mesh_stiffness[m.mesh] * std::sqrt(squared.row(m.output).maxCoeff());
        break;
      case Measure::power:
        row(column++) = band_power_of_squares(plan.band, squared.row(m.output), system.mesh_stiffness[m.mesh]);
        break;
      case Measure::total_power: {
        double sum = 0.0;
        for (std::size_t i = 0; i < plan.delta_of.size(); ++i)
          sum += band_power_of_squares(plan.band, squared.row(plan.delta_of[i]), system.mesh_stiffness[i]);
        row(column++) = sum;
        break;
      }
    }
  }
}

}  // namespace

SweepResult sweep(const Scene& base, const SweepOptions& o, const std::function<void(long, long)>& progress) {
  const auto start = Clock::now();
  const SweepPlan plan = plan_sweep(base, o);
  const std::size_t n0 = o.parameters[0].values.size();
  const std::size_t n1 = o.parameters.size() > 1 ? o.parameters[1].values.size() : 1;
  const long total = static_cast<long>(n0 * n1);
  SweepResult result;
  result.columns = plan.columns;
  result.n_rigid = plan.modes0.n_rigid;
  result.table = Eigen::MatrixXd::Constant(total, static_cast<Eigen::Index>(plan.columns.size()),
                                           std::numeric_limits<double>::quiet_NaN());
  std::mutex mutex;
  std::condition_variable finished;
  int finished_workers = 0;  // guarded by mutex
  std::atomic<long> next{0}, done{0};

  // Each worker takes the next point: the scene changed, its model and modes when the change
  // reaches them, the response, the measures.
  auto work = [&](bool sequential_tracking) {
    SweepTiming timing;
    System system = plan.system0;
    UpdateBase update_base;
    long updates = 0;
    Eigen::MatrixXd tracked;  // previous point's tracked shapes (1-D frequencies)
    for (;;) {
      const long point = next.fetch_add(1);
      if (point >= total) break;
      const std::size_t i0 = static_cast<std::size_t>(point) / n1, i1 = static_cast<std::size_t>(point) % n1;
      auto row = result.table.row(point);
      row(0) = o.parameters[0].values[i0];
      if (o.parameters.size() > 1) row(1) = o.parameters[1].values[i1];
      auto fail = [&](const std::string& why) {
        std::lock_guard<std::mutex> lock(mutex);
        if (result.n_failed++ == 0) result.first_failure = why;
        ++done;
      };
      auto t = Clock::now();
      Scene scene = plan.scene0;
      try {
        plan.keys[0].set(scene, o.parameters[0].values[i0]);
        if (plan.keys.size() > 1) plan.keys[1].set(scene, o.parameters[1].values[i1]);
      } catch (const std::invalid_argument& e) {
        fail(e.what());
        continue;
      }
      if (const auto issue = first_validation_issue(scene)) {
        fail(issue->sentence);
        continue;
      }
      const ModalResult* modes = &plan.modes0;
      ModalResult local;
      std::vector<ErrorComponent> components;
      if (plan.need_response) components = error_components(scene, o.axis, o.excite, o.harmonics, o.unit_error);
      Eigen::MatrixXd projections;  // of the response's probes, when the modes came by an update
      bool updated = false;
      if (plan.kind != ChangeKind::forcing) {
        const GearTrain train = make_gear_train(scene);
        if (plan.update_mesh >= 0) {
          set_mesh_springs(system, train);
          const Eigen::MatrixXd probes =
              plan.need_response ? response_probes(system, components, plan.outputs) : Eigen::MatrixXd(system.n_dofs(), 0);
          timing.model += seconds_since(t);
          t = Clock::now();
          updated = updated_modes(plan, system, train, probes, update_base, local, projections);
          if (!updated) t = Clock::now();
        }
        if (!updated) {
          if (plan.kind == ChangeKind::meshes) set_meshes(system, plan.base_stiffness, train);
          else system = assemble(train);
          timing.model += seconds_since(t);
          t = Clock::now();
          local = solve_modes(system, plan.modal_options);
        }
        timing.eigen += seconds_since(t);
        if (local.status == Status::failed) {
          fail(local.message);
          continue;
        }
        modes = &local;
        if (updated) ++updates;
      }
      SquaredMagnitudes squared;
      if (plan.need_response) {
        t = Clock::now();
        const double zeta = o.damping.value_or(scene.modal_ratio.value_or(plan.zeta));
        if (updated) {
          const Eigen::VectorXd omega = 2.0 * M_PI * modes->frequencies_hz.tail(modes->n_modes() - modes->n_rigid);
          squared = modal_squared_magnitudes(system, omega, projections, components, plan.outputs, plan.band, zeta);
        } else {
          ResponseOptions ro;
          ro.method = o.method;
          ro.damping_ratio = zeta;
          squared = response_squared_magnitudes(system, *modes, components, plan.outputs, plan.band, ro);
        }
        timing.response += seconds_since(t);
      }
      t = Clock::now();
      reduce_measures(plan, system, *modes, squared, sequential_tracking, tracked, row, static_cast<int>(o.parameters.size()));
      timing.reduction += seconds_since(t);
      ++done;
    }
    std::lock_guard<std::mutex> lock(mutex);
    result.timing.model += timing.model;
    result.timing.eigen += timing.eigen;
    result.timing.response += timing.response;
    result.timing.reduction += timing.reduction;
    result.modal_updates += updates;
    ++finished_workers;
    finished.notify_all();
  };

  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (plan.track) threads = 1;  // tracking follows the points in order
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(work, plan.track);
  // What the progress callback threw (a user's interrupt): the workers stop after their point,
  // and it reaches the caller once they are joined.
  std::exception_ptr stopped;
  // Woken by the last worker, so that the sweep returns when its points are done, not at the
  // next tick of the progress clock.
  for (std::unique_lock<std::mutex> lock(mutex); finished_workers < threads;) {
    if (progress) {
      lock.unlock();
      try {
        progress(done.load(), total);
      } catch (...) {
        stopped = std::current_exception();
        next.store(total);
        break;
      }
      lock.lock();
    }
    finished.wait_for(lock, std::chrono::milliseconds(100), [&] { return finished_workers >= threads; });
  }
  for (auto& t : pool) t.join();
  if (stopped) std::rethrow_exception(stopped);
  if (progress) progress(total, total);
  result.wall_seconds = seconds_since(start);
  result.kernel = to_string(kernel_path());
  if (plan.need_response && plan.modes0.status != Status::failed)
    result.not_reached = modes_outside(mesh_modes(plan.system0, plan.modes0), plan.components0, o.band_from, o.band_to);
  return result;
}

std::string sweep_json(const SweepResult& result, const std::string& scene_path) {
  auto rows = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < result.table.rows(); ++i) {
    auto row = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < result.table.cols(); ++j) {
      const double v = result.table(i, j);
      row.push_back(std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr));
    }
    rows.push_back(std::move(row));
  }
  auto not_reached = nlohmann::ordered_json::array();
  for (const MeshMode& m : result.not_reached)
    not_reached.push_back({{"mode", m.mode + 1}, {"hz", m.hz}, {"mesh_share", m.mesh_share}});
  const nlohmann::ordered_json j = {
      {"scene", scene_path},
      {"columns", result.columns},
      {"rows", rows},
      {"n_failed", result.n_failed},
      {"first_failure", result.first_failure},
      {"wall_seconds", result.wall_seconds},
      {"timing", {{"model", result.timing.model}, {"eigen", result.timing.eigen}, {"response", result.timing.response},
                  {"reduction", result.timing.reduction}}},
      {"kernel", result.kernel},
      {"modal_updates", result.modal_updates},
      {"rigid_body_modes", result.n_rigid},
      {"not_reached", not_reached}};
  return j.dump(1) + "\n";
}

}  // namespace gearvib::lumped
