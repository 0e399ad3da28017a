#include "gearvib/lumped/response.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "receptance_kernel.hpp"

namespace gearvib::lumped {

namespace {

constexpr std::complex<double> kI(0.0, 1.0);

/// F = −k_m,j e_j Tᵀ w_j on the solved coordinates, for e_j = 1.
Eigen::VectorXd unit_force(const System& system, int mesh) {
  return -system.mesh_stiffness[mesh] * (system.expansion.transpose() * full_mesh_vector(system, mesh));
}

/// The row g with output = g · U (solved coordinates) before the ω factor and the e term.
Eigen::VectorXd output_row(const System& system, const Output& o) {
  Eigen::VectorXd full = Eigen::VectorXd::Zero(system.n_full_dofs());
  switch (o.quantity) {
    case Quantity::displacement:
    case Quantity::velocity:
    case Quantity::acceleration: full(o.index) = 1.0; break;
    case Quantity::tangential_acceleration:
      full(system.body_offset[o.index] + 3) = system.body_radius[o.index];
      break;
    case Quantity::transmission_error: full = full_mesh_vector(system, o.index); break;
    case Quantity::mesh_force:
      full = system.mesh_stiffness[o.index] * full_mesh_vector(system, o.index);
      break;
  }
  return system.expansion.transpose() * full;
}

/// The factor of the ω-dependence of an output: 1, iω or −ω².
std::complex<double> omega_factor(Quantity q, double omega) {
  switch (q) {
    case Quantity::velocity: return kI * omega;
    case Quantity::acceleration:
    case Quantity::tangential_acceleration: return -omega * omega;
    default: return 1.0;
  }
}

/// The part of an output that the error itself contributes: e_j for δ_j, k_j e_j for F_m,j.
std::complex<double> direct_term(const System& system, const Output& o, const ErrorComponent& c) {
  if (o.index != c.mesh) return 0.0;
  if (o.quantity == Quantity::transmission_error) return c.amplitude;
  if (o.quantity == Quantity::mesh_force) return system.mesh_stiffness[c.mesh] * c.amplitude;
  return 0.0;
}

int kept_modes(const ModalResult& modes, const ResponseOptions& options) {
  return options.n_modes < 0 ? modes.n_modes() : std::min(options.n_modes, modes.n_modes());
}

/// 1 / (ω_r² − ω² + 2iζω_rω); rigid-body modes are undamped.
std::complex<double> modal_receptance(const ModalResult& modes, int r, double omega, double zeta) {
  const double wr = r < modes.n_rigid ? 0.0 : 2.0 * M_PI * modes.frequencies_hz(r);
  return 1.0 / std::complex<double>(wr * wr - omega * omega, 2.0 * zeta * wr * omega);
}

}  // namespace

std::vector<double> mesh_frequency_ratios(const Scene& scene) {
  std::vector<double> ratios;
  double shaft = 1.0;  // shaft speed of pinion j relative to pinion 1
  for (const GearPair& m : scene.meshes) {
    ratios.push_back(shaft * m.pinion.teeth / scene.meshes.front().pinion.teeth);
    shaft *= static_cast<double>(m.pinion.teeth) / m.gear.teeth;
  }
  return ratios;
}

Scene with_unit_errors(Scene scene) {
  for (auto& m : scene.meshes)
    if (m.transmission_error.empty()) m.transmission_error.push_back({1, 1.0, 0.0});
  return scene;
}

std::vector<ErrorComponent> error_components(const Scene& scene, Axis axis, int excite,
                                             const std::vector<int>& harmonics, bool unit_error) {
  const auto ratios = mesh_frequency_ratios(scene);
  std::vector<ErrorComponent> components;
  for (int j = 0; j < scene.n_meshes(); ++j) {
    if (excite >= 0 && j != excite) continue;
    for (const auto& e : scene.meshes[j].transmission_error) {
      if (!harmonics.empty() && std::find(harmonics.begin(), harmonics.end(), e.harmonic) == harmonics.end())
        continue;
      ErrorComponent c;
      c.mesh = j;
      c.harmonic = e.harmonic;
      c.amplitude = std::polar(unit_error ? 1.0 : e.amplitude, e.phase * M_PI / 180.0);
      c.frequency_ratio = axis == Axis::mesh_frequency ? e.harmonic * ratios[j] : 1.0;
      components.push_back(c);
    }
  }
  return components;
}

Output parse_output(const System& system, const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("output '" + spec + "': expected KIND:WHAT, e.g. force:1, acc:gear2.theta_x");
  const std::string kind = spec.substr(0, colon), what = spec.substr(colon + 1);
  Output o;
  o.label = spec;
  if (kind == "force" || kind == "delta") {
    int mesh = 0;
    try {
      std::size_t used = 0;
      mesh = std::stoi(what, &used);
      if (used != what.size()) mesh = 0;
    } catch (const std::exception&) {
      mesh = 0;
    }
    const int n = static_cast<int>(system.mesh_stiffness.size());
    if (mesh < 1 || mesh > n)
      throw std::invalid_argument("output '" + spec + "': the mesh must be 1.." + std::to_string(n));
    o.quantity = kind == "force" ? Quantity::mesh_force : Quantity::transmission_error;
    o.index = mesh - 1;
    o.unit = kind == "force" ? "N" : "m";
    return o;
  }
  if (kind == "tangential_acc") {
    for (std::size_t b = 0; b < system.body_offset.size(); ++b) {
      const std::string& label = system.full_coordinates[system.body_offset[b]].label;
      if (label.substr(0, label.find('.')) == what) {
        o.quantity = Quantity::tangential_acceleration;
        o.index = static_cast<int>(b);
        o.unit = "m/s^2";
        return o;
      }
    }
    throw std::invalid_argument("output '" + spec + "': no gear body named '" + what + "' (pinion1, gear1, ...)");
  }
  if (kind == "disp" || kind == "vel" || kind == "acc") {
    for (int f = 0; f < system.n_full_dofs(); ++f) {
      if (system.full_coordinates[f].label != what) continue;
      const bool rotation = what.find("theta") != std::string::npos;
      o.quantity = kind == "disp" ? Quantity::displacement
                                  : kind == "vel" ? Quantity::velocity : Quantity::acceleration;
      o.index = f;
      o.unit = std::string(rotation ? "rad" : "m") + (kind == "vel" ? "/s" : kind == "acc" ? "/s^2" : "");
      return o;
    }
    throw std::invalid_argument("output '" + spec + "': no coordinate '" + what +
                                "' (labels as in gearvib modes --json full_coordinates)");
  }
  throw std::invalid_argument("output '" + spec + "': KIND must be force, delta, disp, vel, acc or tangential_acc");
}

namespace {

/// C = M Q diag(2ζω_r) Qᵀ M: modal damping, as Q^-T = M Q for mass-normalised Q.
Eigen::MatrixXd modal_damping(const System& system, const ModalResult& modes, double zeta) {
  Eigen::VectorXd damping = Eigen::VectorXd::Zero(modes.n_modes());
  for (int r = modes.n_rigid; r < modes.n_modes(); ++r) damping(r) = 2.0 * zeta * 2.0 * M_PI * modes.frequencies_hz(r);
  const Eigen::MatrixXd MQ = system.mass.asDiagonal() * modes.shapes;
  return MQ * damping.asDiagonal() * MQ.transpose();
}

/// The LU factors of K − ω²M + iωC.
Eigen::PartialPivLU<Eigen::MatrixXcd> dynamic_stiffness(const System& system, const Eigen::MatrixXd& C, double omega) {
  Eigen::MatrixXcd D = system.stiffness.cast<std::complex<double>>();
  D.diagonal() -= (omega * omega * system.mass).cast<std::complex<double>>();
  D += kI * omega * C;
  return Eigen::PartialPivLU<Eigen::MatrixXcd>(D);
}

}  // namespace

Eigen::VectorXcd harmonic_response(const System& system, const ModalResult& modes,
                                   const ErrorComponent& c, double omega,
                                   const ResponseOptions& options) {
  const Eigen::VectorXcd F = (unit_force(system, c.mesh) * c.amplitude).eval();
  if (options.method == ResponseMethod::direct)
    return dynamic_stiffness(system, modal_damping(system, modes, options.damping_ratio), omega).solve(F);
  const Eigen::MatrixXd& Q = modes.shapes;
  Eigen::VectorXcd u = Eigen::VectorXcd::Zero(system.n_dofs());
  for (int r = 0; r < kept_modes(modes, options); ++r)
    u += Q.col(r) * (Q.col(r).dot(F.real()) + kI * Q.col(r).dot(F.imag())) *
         modal_receptance(modes, r, omega, options.damping_ratio);
  return u;
}

std::complex<double> output_value(const System& system, const Output& o, const ErrorComponent& c,
                                  const Eigen::VectorXcd& u, double omega) {
  const Eigen::VectorXd g = output_row(system, o);
  const std::complex<double> value = (g.cast<std::complex<double>>().transpose() * u)(0);
  return omega_factor(o.quantity, omega) * value + direct_term(system, o, c);
}

Eigen::MatrixXd response_magnitudes(const System& system, const ModalResult& modes,
                                    const std::vector<ErrorComponent>& components,
                                    const std::vector<Output>& outputs, const Eigen::VectorXd& x_hz,
                                    const ResponseOptions& options) {
  return response_squared_magnitudes(system, modes, components, outputs, x_hz, options).cwiseSqrt();
}

SquaredMagnitudes response_squared_magnitudes(const System& system, const ModalResult& modes,
                                              const std::vector<ErrorComponent>& components,
                                              const std::vector<Output>& outputs, const Eigen::VectorXd& x_hz,
                                              const ResponseOptions& options) {
  const int n_out = static_cast<int>(outputs.size());
  const int n_x = static_cast<int>(x_hz.size());
  if (options.method == ResponseMethod::direct) {
    Eigen::MatrixXd G(n_out, system.n_dofs());  // output = factor(ω) · G U + direct term
    for (int o = 0; o < n_out; ++o) G.row(o) = output_row(system, outputs[o]).transpose();
    Eigen::MatrixXd power = Eigen::MatrixXd::Zero(n_out, n_x);  // Σ |Y|²
    const Eigen::MatrixXd C = modal_damping(system, modes, options.damping_ratio);
    // Components of one harmonic at one frequency add coherently; others in power.
    std::vector<bool> done(components.size(), false);
    for (std::size_t c0 = 0; c0 < components.size(); ++c0) {
      if (done[c0]) continue;
      std::vector<std::size_t> group;
      for (std::size_t c = c0; c < components.size(); ++c)
        if (!done[c] && components[c].frequency_ratio == components[c0].frequency_ratio &&
            components[c].harmonic == components[c0].harmonic)
          group.push_back(c), done[c] = true;
      // One factorisation per frequency serves every component of the group.
      Eigen::MatrixXcd F(system.n_dofs(), static_cast<Eigen::Index>(group.size()));
      for (std::size_t g = 0; g < group.size(); ++g)
        F.col(static_cast<Eigen::Index>(g)) = unit_force(system, components[group[g]].mesh) * components[group[g]].amplitude;
      for (int p = 0; p < n_x; ++p) {
        const double omega = 2.0 * M_PI * components[c0].frequency_ratio * x_hz(p);
        const Eigen::MatrixXcd U = dynamic_stiffness(system, C, omega).solve(F);
        const Eigen::MatrixXcd Y = G.cast<std::complex<double>>() * U;  // outputs × components
        for (int o = 0; o < n_out; ++o) {
          std::complex<double> sum = 0.0;
          for (std::size_t g = 0; g < group.size(); ++g)
            sum += omega_factor(outputs[o].quantity, omega) * Y(o, static_cast<Eigen::Index>(g)) +
                   direct_term(system, outputs[o], components[group[g]]);
          power(o, p) += std::norm(sum);
        }
      }
    }
    return power;
  }
  // Rigid-body modes are left out: a transmission-error force −k e w does no work on a motion
  // that does not deform the mesh (w · φ_rigid = 0), so their terms vanish.
  const int first = modes.n_rigid;
  const int n_modes = std::max(0, kept_modes(modes, options) - first);
  Eigen::VectorXd omega(n_modes);
  for (int r = 0; r < n_modes; ++r) omega(r) = 2.0 * M_PI * modes.frequencies_hz(first + r);
  const Eigen::MatrixXd projections =
      modes.shapes.middleCols(first, n_modes).transpose() * response_probes(system, components, outputs);
  return modal_squared_magnitudes(system, omega, projections, components, outputs, x_hz, options.damping_ratio);
}

Eigen::MatrixXd response_probes(const System& system, const std::vector<ErrorComponent>& components,
                                const std::vector<Output>& outputs) {
  const auto n_out = static_cast<Eigen::Index>(outputs.size());
  Eigen::MatrixXd probes(system.n_dofs(), n_out + static_cast<Eigen::Index>(components.size()));
  for (Eigen::Index o = 0; o < n_out; ++o) probes.col(o) = output_row(system, outputs[static_cast<std::size_t>(o)]);
  for (std::size_t c = 0; c < components.size(); ++c)
    probes.col(n_out + static_cast<Eigen::Index>(c)) = unit_force(system, components[c].mesh);
  return probes;
}

SquaredMagnitudes modal_squared_magnitudes(const System& system, const Eigen::VectorXd& omega,
                                           const Eigen::MatrixXd& projections,
                                           const std::vector<ErrorComponent>& components,
                                           const std::vector<Output>& outputs, const Eigen::VectorXd& x_hz, double zeta) {
  const int n_out = static_cast<int>(outputs.size());
  const int n_x = static_cast<int>(x_hz.size());
  const int n_modes = static_cast<int>(omega.size());
  constexpr int kBlock = kReceptanceBlock;
  const int n_pad = (n_x + kBlock - 1) / kBlock * kBlock;
  thread_local std::vector<double> w, g, f_re, f_im, y_re, y_im;
  SquaredMagnitudes power = SquaredMagnitudes::Zero(n_out, n_x);
  w.resize(static_cast<std::size_t>(n_pad));
  g.resize(static_cast<std::size_t>(n_out) * n_modes);  // g_o,r = g_o · φ_r, output fastest
  for (int r = 0; r < n_modes; ++r)
    for (int o = 0; o < n_out; ++o) g[static_cast<std::size_t>(o + n_out * r)] = projections(r, o);
  const KernelPath path = kernel_path();
  // Components that share a frequency ratio (all of them on the excitation axis) share the
  // receptances. Components of one harmonic at one frequency add coherently (the meshes excited
  // together: the phase of e_1,k against e_2,k of a unity-ratio pair matters), so each
  // harmonic is one complex modal force f_r = Σ_c e_c φ_r·F_c and Y_o = Σ_r (g_o·φ_r) f_r H_r;
  // different harmonics add in power, as the paper's incoherent harmonics, and so do different
  // frequencies.
  std::vector<bool> done(components.size(), false);
  for (std::size_t c0 = 0; c0 < components.size(); ++c0) {
    if (done[c0]) continue;
    const double ratio = components[c0].frequency_ratio;
    std::vector<std::vector<std::size_t>> by_harmonic;  // the group's components per harmonic
    for (std::size_t c = c0; c < components.size(); ++c) {
      if (done[c] || components[c].frequency_ratio != ratio) continue;
      done[c] = true;
      auto it = std::find_if(by_harmonic.begin(), by_harmonic.end(),
                             [&](const auto& m) { return components[m.front()].harmonic == components[c].harmonic; });
      if (it == by_harmonic.end()) by_harmonic.push_back({c});
      else it->push_back(c);
    }
    const int groups = static_cast<int>(by_harmonic.size()), rows = n_out * groups;
    f_re.assign(static_cast<std::size_t>(groups) * n_modes, 0.0);
    f_im.assign(f_re.size(), 0.0);
    for (int h = 0; h < groups; ++h)
      for (std::size_t c : by_harmonic[static_cast<std::size_t>(h)]) {
        const double er = components[c].amplitude.real(), ei = components[c].amplitude.imag();
        for (int r = 0; r < n_modes; ++r) {
          const double force = projections(r, n_out + static_cast<Eigen::Index>(c));
          f_re[static_cast<std::size_t>(h + groups * r)] += er * force;
          f_im[static_cast<std::size_t>(h + groups * r)] += ei * force;
        }
      }
    for (int p = 0; p < n_pad; ++p) w[p] = 2.0 * M_PI * ratio * x_hz(std::min(p, n_x - 1));
    y_re.resize(static_cast<std::size_t>(rows) * n_pad);
    y_im.resize(y_re.size());
    sum_receptances(path, g.data(), n_out, f_re.data(), f_im.data(), groups, omega.data(), n_modes, zeta, w.data(), n_pad,
                    y_re.data(), y_im.data());
    for (std::size_t h = 0; h < by_harmonic.size(); ++h)
      for (int o = 0; o < n_out; ++o) {
        std::complex<double> d = 0.0;
        for (std::size_t c : by_harmonic[h]) d += direct_term(system, outputs[o], components[c]);
        const double* __restrict yr = y_re.data() + (h * n_out + o) * n_pad;
        const double* __restrict yi = y_im.data() + (h * n_out + o) * n_pad;
        const double* __restrict omega_p = w.data();
        double* __restrict acc = power.data() + static_cast<Eigen::Index>(o) * n_x;
        const double dr = d.real(), di = d.imag();
        switch (outputs[o].quantity) {
          case Quantity::velocity:  // iω Y
            for (int p = 0; p < n_x; ++p) {
              const double re = -omega_p[p] * yi[p] + dr, im = omega_p[p] * yr[p] + di;
              acc[p] += re * re + im * im;
            }
            break;
          case Quantity::acceleration:
          case Quantity::tangential_acceleration:  // −ω² Y
            for (int p = 0; p < n_x; ++p) {
              const double f = -omega_p[p] * omega_p[p];
              const double re = f * yr[p] + dr, im = f * yi[p] + di;
              acc[p] += re * re + im * im;
            }
            break;
          default:
            for (int p = 0; p < n_x; ++p) {
              const double re = yr[p] + dr, im = yi[p] + di;
              acc[p] += re * re + im * im;
            }
        }
      }
  }
  return power;
}

double band_power(const Eigen::VectorXd& x, const Eigen::VectorXd& delta, double stiffness) {
  return band_power_of_squares(x, delta.array().square().matrix().transpose(), stiffness);
}

double band_power_of_squares(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::RowVectorXd>& delta2,
                             double stiffness) {
  // four partial sums, so that the additions do not wait on each other
  double sum[4] = {0.0, 0.0, 0.0, 0.0};
  Eigen::Index p = 1;
  for (; p + 3 < x.size(); p += 4)
    for (int k = 0; k < 4; ++k) sum[k] += 0.5 * (x(p + k) - x(p + k - 1)) * (delta2(p + k) + delta2(p + k - 1));
  for (; p < x.size(); ++p) sum[0] += 0.5 * (x(p) - x(p - 1)) * (delta2(p) + delta2(p - 1));
  return stiffness * ((sum[0] + sum[1]) + (sum[2] + sum[3]));
}

std::vector<MeshMode> mesh_modes(const System& system, const ModalResult& modes, double min_share) {
  std::vector<MeshMode> out;
  const std::vector<ModeClass> classes = classify_modes(system, modes);
  for (int m = modes.n_rigid; m < modes.n_modes(); ++m) {
    double share = 0.0;
    for (double s : classes[static_cast<std::size_t>(m)].mesh_energy_share) share += s;
    if (share >= min_share) out.push_back({m, modes.frequencies_hz(m), share});
  }
  return out;
}

std::vector<MeshMode> modes_outside(const std::vector<MeshMode>& candidates, const std::vector<ErrorComponent>& components,
                                    double x_from, double x_to) {
  std::vector<MeshMode> out;
  for (const MeshMode& m : candidates) {
    bool reached = false;
    for (const ErrorComponent& c : components)
      reached = reached || (c.frequency_ratio * x_from <= m.hz && m.hz <= c.frequency_ratio * x_to);
    if (!reached) out.push_back(m);
  }
  return out;
}

std::vector<Resonance> resonances(const std::vector<MeshMode>& candidates, const std::vector<ErrorComponent>& components,
                                  double x_from, double x_to) {
  std::vector<Resonance> out;
  for (const MeshMode& m : candidates)
    for (const ErrorComponent& c : components) {
      const double x = m.hz / c.frequency_ratio;
      if (x < x_from || x > x_to) continue;
      const auto same = std::find_if(out.begin(), out.end(), [&](const Resonance& r) {
        return r.mode == m.mode && std::abs(r.x_hz - x) <= 1e-9 * x;
      });
      if (same == out.end()) out.push_back({m.mode, x, c.harmonic, c.mesh});
      else if (std::make_pair(c.mesh, c.harmonic) < std::make_pair(same->mesh, same->harmonic)) same->mesh = c.mesh, same->harmonic = c.harmonic;
    }
  std::sort(out.begin(), out.end(), [](const Resonance& a, const Resonance& b) { return a.x_hz < b.x_hz; });
  return out;
}

namespace {

/// What a response request excites, checked: the scene with its errors, and its components.
std::pair<Scene, std::vector<ErrorComponent>> excitation(const Scene& scene, const ResponseRequest& r) {
  const double zeta = r.options.damping_ratio;
  io::require(zeta >= 0.0 && zeta < 1.0, "ResponseOptions", "damping_ratio", io::format_number(zeta),
              "a forced response needs a modal damping ratio in [0, 1) ([damping] modal_ratio)");
  io::require(r.excite >= -1 && r.excite < scene.n_meshes(), "ResponseRequest", "excite", std::to_string(r.excite + 1),
              "must be a mesh 1.." + std::to_string(scene.n_meshes()));
  Scene excited = r.unit_error ? with_unit_errors(scene) : scene;
  std::vector<ErrorComponent> components = error_components(excited, r.axis, r.excite, r.harmonics, r.unit_error);
  if (components.empty())
    throw io::InputError("ResponseRequest::unit_error: no transmission error to excite with: add "
                         "[[mesh.transmission_error]] tables, or excite with unit errors (check the excited mesh and "
                         "harmonics)",
                         "ResponseRequest::unit_error");
  return {std::move(excited), std::move(components)};
}

}  // namespace

double response_reach(const Scene& scene, const ResponseRequest& request, double floor_hz) {
  const auto [excited, components] = excitation(scene, request);
  const System system = assemble(make_gear_train(excited));
  const ModalResult modes = solve_modes(system);
  if (modes.status == Status::failed) return floor_hz;  // response_curves() reports it
  double least_ratio = components.front().frequency_ratio, highest = 0.0;
  for (const ErrorComponent& c : components) least_ratio = std::min(least_ratio, c.frequency_ratio);
  for (const MeshMode& m : mesh_modes(system, modes)) highest = std::max(highest, m.hz);
  return std::max(floor_hz, 100.0 * std::ceil(1.2 * highest / least_ratio / 100.0));
}

ResponseCurves response_curves(const Scene& scene, const ResponseRequest& r) {
  const auto [excited, components] = excitation(scene, r);
  ResponseCurves c;
  c.n_components = static_cast<int>(components.size());
  c.system = assemble(make_gear_train(excited));
  c.modes = solve_modes(c.system);
  if (c.modes.status == Status::failed) return c;
  if (r.x_hz.size() > 0) {
    const auto candidates = mesh_modes(c.system, c.modes);
    c.outside = modes_outside(candidates, components, r.x_hz(0), r.x_hz(r.x_hz.size() - 1));
    c.resonances = resonances(candidates, components, r.x_hz(0), r.x_hz(r.x_hz.size() - 1));
  }
  if (r.options.method == ResponseMethod::modal && r.options.n_modes != -1) {
    io::require(r.options.n_modes >= 1, "ResponseOptions", "n_modes", std::to_string(r.options.n_modes),
                "must be >= 1 (the lowest N modes; -1 for all)");
    io::require(r.options.n_modes > c.modes.n_rigid, "ResponseOptions", "n_modes", std::to_string(r.options.n_modes),
                "keeps only rigid-body modes: the model has " + std::to_string(c.modes.n_rigid) +
                    " (their response is no dynamics, only k e); keep at least " + std::to_string(c.modes.n_rigid + 1));
  }
  try {
    for (const auto& spec : r.outputs) c.outputs.push_back(parse_output(c.system, spec));
    if (c.outputs.empty())
      for (int i = 1; i <= scene.n_meshes(); ++i) c.outputs.push_back(parse_output(c.system, "force:" + std::to_string(i)));
  } catch (const std::invalid_argument& e) {
    throw io::InputError(std::string("ResponseRequest::outputs ") + e.what(), "ResponseRequest::outputs");
  }
  std::vector<Output> all = c.outputs;  // and δ of every mesh, for the mesh power
  for (int i = 1; i <= scene.n_meshes(); ++i) all.push_back(parse_output(c.system, "delta:" + std::to_string(i)));
  const Eigen::MatrixXd magnitude = response_magnitudes(c.system, c.modes, components, all, r.x_hz, r.options);
  const auto n_out = static_cast<Eigen::Index>(c.outputs.size());
  c.magnitude = magnitude.topRows(n_out);
  for (Eigen::Index k = 0; k < n_out; ++k) {
    Eigen::Index at = 0;
    c.peak.push_back(c.magnitude.row(k).maxCoeff(&at));
    c.peak_at.push_back(static_cast<int>(at));
  }
  for (int i = 0; i < scene.n_meshes(); ++i) {
    c.mesh_power.push_back(band_power(r.x_hz, magnitude.row(n_out + i).transpose(), c.system.mesh_stiffness[i]));
    c.total_power += c.mesh_power.back();
  }
  return c;
}

Eigen::VectorXd frequency_grid(double from_hz, double to_hz, int points, double step_hz,
                               const std::array<std::string, 3>& names) {
  if (!(from_hz > 0.0))
    throw io::InputError(names[0] + " = " + io::format_number(from_hz) + ": must be > 0 Hz", names[0]);
  if (!(to_hz > from_hz))
    throw io::InputError(names[1] + " = " + io::format_number(to_hz) + ": must be above " + names[0] + " (" +
                             io::format_number(from_hz) + " Hz)",
                         names[1]);
  int n = points;
  if (step_hz > 0.0) n = static_cast<int>(std::floor((to_hz - from_hz) / step_hz + 1e-9)) + 1;
  if (n < 2 || n > 10000000)
    throw io::InputError(names[2] + " = " + std::to_string(n) + ": must lie in 2..10000000", names[2]);
  if (step_hz > 0.0) return Eigen::VectorXd::LinSpaced(n, from_hz, from_hz + (n - 1) * step_hz);
  return Eigen::VectorXd::LinSpaced(n, from_hz, to_hz);
}

}  // namespace gearvib::lumped
