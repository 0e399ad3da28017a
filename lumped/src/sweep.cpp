#include "gearvib/lumped/sweep.hpp"

#include <atomic>
#include <chrono>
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

SweepResult sweep(const Scene& base, const SweepOptions& o, const std::function<void(long, long)>& progress) {
  const auto start = Clock::now();
  if (o.parameters.empty() || o.parameters.size() > 2)
    throw io::InputError("SweepOptions::parameters: a sweep takes one or two parameters", "SweepOptions::parameters");
  if (o.measures.empty())
    throw io::InputError("SweepOptions::measures: a sweep needs at least one measure", "SweepOptions::measures");
  std::vector<SceneKey> keys;
  ChangeKind kind = ChangeKind::forcing;
  for (const auto& p : o.parameters) {
    if (p.values.empty()) throw std::invalid_argument(p.path + ": no values");
    keys.push_back(scene_key(base, p.path));
    kind = std::max(kind, keys.back().kind);
  }

  const Scene scene0 = o.unit_error ? with_unit_errors(base) : base;
  const GearTrain train0 = make_gear_train(scene0);
  const System system0 = assemble(train0);

  // Measures and the response outputs they need.
  std::vector<Measure> measures;
  std::vector<Output> outputs;
  bool need_response = false, track = false;
  std::vector<std::string> columns;
  for (const auto& p : o.parameters) columns.push_back(p.path);
  const int n = scene0.n_meshes();
  std::vector<int> delta_of(n, -1);  // one δ output per mesh, shared by the measures
  auto delta_output = [&](int mesh) {
    if (delta_of[mesh] < 0) {
      outputs.push_back(parse_output(system0, "delta:" + std::to_string(mesh + 1)));
      delta_of[mesh] = static_cast<int>(outputs.size()) - 1;
    }
    return delta_of[mesh];
  };
  int n_freq = 0;
  ModalOptions modal_options;
  modal_options.diagnostics = false;
  modal_options.check_null_space = false;
  const ModalResult modes0 = solve_modes(system0, modal_options);
  for (const auto& spec : o.measures) {
    if (spec == "frequencies") {
      const int flexible = modes0.n_modes() - modes0.n_rigid;
      n_freq = o.n_frequencies > 0 ? std::min(o.n_frequencies, flexible) : flexible;
      measures.push_back({Measure::frequencies});
      for (int k = 0; k < n_freq; ++k) columns.push_back("f" + std::to_string(k + 1) + "_hz");
      track = o.parameters.size() == 1;
    } else if (spec.rfind("peak_force:", 0) == 0) {
      // F_m,i = k_m,i δ_i: the peak force comes from the same δ output as the power.
      const int mesh = mesh_number(spec.substr(11), n, spec);
      measures.push_back({Measure::peak_force, delta_output(mesh), mesh});
      columns.push_back("peak_force_" + std::to_string(mesh + 1) + "_n");
      need_response = true;
    } else if (spec.rfind("power:", 0) == 0) {
      const int mesh = mesh_number(spec.substr(6), n, spec);
      measures.push_back({Measure::power, delta_output(mesh), mesh});
      columns.push_back("power_" + std::to_string(mesh + 1) + "_w");
      need_response = true;
    } else if (spec == "power") {
      for (int i = 0; i < n; ++i) delta_output(i);
      measures.push_back({Measure::total_power, -1, -1});
      columns.push_back("power_total_w");
      need_response = true;
    } else if (spec.rfind("peak:", 0) == 0) {
      outputs.push_back(parse_output(system0, spec.substr(5)));
      measures.push_back({Measure::peak, static_cast<int>(outputs.size()) - 1, -1});
      columns.push_back("peak_" + spec.substr(5) + "_" + outputs.back().unit);
      need_response = true;
    } else {
      throw std::invalid_argument("measure '" + spec + "': expected frequencies, peak_force:I, power:I, power or peak:OUTPUT");
    }
  }
  Eigen::VectorXd band;
  double zeta = 0.0;
  if (need_response) {
    if (!(o.band_from > 0.0) || !(o.band_to > o.band_from) || !(o.band_step > 0.0))
      throw std::invalid_argument("band " + format_number(o.band_from) + ":" + format_number(o.band_to) +
                                  " step " + format_number(o.band_step) + ": need 0 < from < to and step > 0");
    const int count = static_cast<int>(std::floor((o.band_to - o.band_from) / o.band_step + 1e-9)) + 1;
    band = Eigen::VectorXd::LinSpaced(count, o.band_from, o.band_from + (count - 1) * o.band_step);
    zeta = o.damping.value_or(base.modal_ratio.value_or(-1.0));
    if (!(zeta >= 0.0 && zeta < 1.0))
      throw io::InputError("SweepOptions::damping: response measures need [damping] modal_ratio in the scene or a damping ratio",
                           "SweepOptions::damping");
    if (error_components(scene0, o.axis, o.excite, o.harmonics, o.unit_error).empty())
      throw io::InputError("SweepOptions::unit_error: no transmission error to excite with: add [[mesh.transmission_error]] "
                           "or excite with unit errors", "SweepOptions::unit_error");
  }

  const std::size_t n0 = o.parameters[0].values.size();
  const std::size_t n1 = o.parameters.size() > 1 ? o.parameters[1].values.size() : 1;
  const long total = static_cast<long>(n0 * n1);
  SweepResult result;
  result.columns = columns;
  result.table = Eigen::MatrixXd::Constant(total, static_cast<Eigen::Index>(columns.size()),
                                           std::numeric_limits<double>::quiet_NaN());
  const Eigen::MatrixXd base_stiffness = kind == ChangeKind::meshes ? stiffness_without_meshes(train0) : Eigen::MatrixXd();
  std::mutex mutex;
  std::atomic<long> next{0}, done{0};

  auto work = [&](bool sequential_tracking) {
    SweepTiming timing;
    System system = system0;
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
      };
      auto t = Clock::now();
      Scene scene = scene0;
      try {
        keys[0].set(scene, o.parameters[0].values[i0]);
        if (keys.size() > 1) keys[1].set(scene, o.parameters[1].values[i1]);
      } catch (const std::invalid_argument& e) {
        fail(e.what());
        ++done;
        continue;
      }
      if (const auto issue = first_validation_issue(scene)) {
        fail(issue->sentence);
        ++done;
        continue;
      }
      const ModalResult* modes = &modes0;
      ModalResult local;
      if (kind != ChangeKind::forcing) {
        const GearTrain train = make_gear_train(scene);
        if (kind == ChangeKind::meshes) set_meshes(system, base_stiffness, train);
        else system = assemble(train);
        timing.model += seconds_since(t);
        t = Clock::now();
        local = solve_modes(system, modal_options);
        timing.eigen += seconds_since(t);
        if (local.status == Status::failed) {
          fail(local.message);
          ++done;
          continue;
        }
        modes = &local;
      }
      int column = static_cast<int>(o.parameters.size());
      Eigen::MatrixXd magnitude;
      if (need_response) {
        t = Clock::now();
        ResponseOptions ro;
        ro.method = o.method;
        ro.damping_ratio = o.damping.value_or(scene.modal_ratio.value_or(zeta));
        magnitude = response_magnitudes(system, *modes, error_components(scene, o.axis, o.excite, o.harmonics, o.unit_error),
                                        outputs, band, ro);
        timing.response += seconds_since(t);
      }
      t = Clock::now();
      for (const Measure& m : measures) {
        switch (m.kind) {
          case Measure::frequencies: {
            const int first = modes->n_rigid;
            const int flexible = modes->n_modes() - first;
            std::vector<int> order(std::min(n_freq, flexible));
            for (std::size_t k = 0; k < order.size(); ++k) order[k] = first + static_cast<int>(k);
            if (sequential_tracking && tracked.cols() > 0 && flexible >= tracked.cols()) {
              const Eigen::MatrixXd current = modes->shapes.middleCols(first, flexible);
              const Eigen::MatrixXd mac = compare::mac(tracked, current, Eigen::MatrixXd(system.mass.asDiagonal()));
              const auto assignment = compare::min_cost_assignment(Eigen::MatrixXd::Ones(mac.rows(), mac.cols()) - mac);
              for (std::size_t k = 0; k < order.size(); ++k) order[k] = first + assignment[k];
            }
            if (sequential_tracking) {
              tracked.resize(system.n_dofs(), static_cast<Eigen::Index>(order.size()));
              for (std::size_t k = 0; k < order.size(); ++k) tracked.col(static_cast<Eigen::Index>(k)) = modes->shapes.col(order[k]);
            }
            for (std::size_t k = 0; k < order.size(); ++k) row(column + static_cast<int>(k)) = modes->frequencies_hz(order[k]);
            column += n_freq;
            break;
          }
          case Measure::peak: row(column++) = magnitude.row(m.output).maxCoeff(); break;
          case Measure::peak_force:
            row(column++) = system.mesh_stiffness[m.mesh] * magnitude.row(m.output).maxCoeff();
            break;
          case Measure::power:
            row(column++) = band_power(band, magnitude.row(m.output).transpose(), system.mesh_stiffness[m.mesh]);
            break;
          case Measure::total_power: {
            double sum = 0.0;
            for (int i = 0; i < n; ++i)
              sum += band_power(band, magnitude.row(delta_of[i]).transpose(), system.mesh_stiffness[i]);
            row(column++) = sum;
            break;
          }
        }
      }
      timing.reduction += seconds_since(t);
      ++done;
    }
    std::lock_guard<std::mutex> lock(mutex);
    result.timing.model += timing.model;
    result.timing.eigen += timing.eigen;
    result.timing.response += timing.response;
    result.timing.reduction += timing.reduction;
  };

  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (track) threads = 1;  // tracking follows the points in order
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(work, track);
  // What the progress callback threw (a user's interrupt): the workers stop after their point,
  // and it reaches the caller once they are joined.
  std::exception_ptr stopped;
  while (done.load() < total) {
    if (progress) {
      try {
        progress(done.load(), total);
      } catch (...) {
        stopped = std::current_exception();
        next.store(total);
        break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (auto& t : pool) t.join();
  if (stopped) std::rethrow_exception(stopped);
  if (progress) progress(total, total);
  result.wall_seconds = seconds_since(start);
  return result;
}

}  // namespace gearvib::lumped
