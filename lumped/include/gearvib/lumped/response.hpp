#pragma once
/// \file
/// Forced response to transmission-error excitation (the paper's Section 2, end): direct
/// solution of (K − ω²M + iωC)U = F with modal damping, or modal expansion.

#include <array>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/scene.hpp"
#include "gearvib/lumped/system.hpp"

namespace gearvib::lumped {

/// One harmonic of one mesh's static transmission error: e_j,k = amplitude · exp(iΦ).
struct ErrorComponent {
  int mesh = 0;                       ///< j, 0-based
  int harmonic = 1;                   ///< k
  std::complex<double> amplitude;     ///< m, complex (phase Φ_j,k)
  double frequency_ratio = 1.0;       ///< excitation frequency = frequency_ratio · x
};

/// What the x-axis of a response is.
enum class Axis {
  mesh_frequency,  ///< x = mesh-1 mesh frequency; harmonic k of mesh j excites at k f_m,j(x)
  excitation,      ///< x = the excitation frequency of every component
};

/// f_m,j / f_m,1 for every mesh j from the teeth (each counter-shaft turns at the previous
/// shaft speed × N_p,i/N_g,i; f_m,j = N_p,j × its shaft speed).
std::vector<double> mesh_frequency_ratios(const Scene& scene);

/// The scene with a 1 m fundamental (harmonic 1, phase 0) on every mesh that has no
/// transmission-error table, for studies per unit error.
Scene with_unit_errors(Scene scene);

/// The error components of the scene's [[mesh.transmission_error]] tables: only mesh
/// `excite` (0-based) when ≥ 0, only the harmonics in `harmonics` when not empty, and with
/// |e| = 1 m (phase kept) when `unit_error`. Frequency ratios follow `axis`.
std::vector<ErrorComponent> error_components(const Scene& scene, Axis axis, int excite = -1,
                                             const std::vector<int>& harmonics = {},
                                             bool unit_error = false);

/// A response quantity.
enum class Quantity {
  displacement,             ///< of a full coordinate (m or rad)
  velocity,                 ///< iω ×
  acceleration,             ///< −ω² ×
  tangential_acceleration,  ///< r_pitch · θ̈_x of a body (m/s²), the paper's r_g,2 θ̈_x,g2
  transmission_error,       ///< dynamic transmission error δ_i = w_i · u + e_i (m)
  mesh_force,               ///< F_m,i = k_m,i δ_i (N)
};

/// One output: a quantity of a full coordinate, a body or a mesh (all 0-based).
struct Output {
  Quantity quantity = Quantity::mesh_force;
  int index = 0;      ///< full coordinate, body, or mesh
  std::string label;  ///< e.g. `force:1`, `acc:gear2.theta_x`
  std::string unit;   ///< e.g. `N`, `m/s^2`
};

/// Parses an output specification: `force:I`, `delta:I` (meshes 1-based), `disp:LABEL`,
/// `vel:LABEL`, `acc:LABEL` (full coordinate labels as in `full_coordinates`) or
/// `tangential_acc:BODY` (`gear2`). Throws std::invalid_argument with the rule.
Output parse_output(const System& system, const std::string& spec);

/// How to solve for the response.
enum class ResponseMethod { direct, modal };

/// Options of response_magnitudes().
struct ResponseOptions {
  ResponseMethod method = ResponseMethod::modal;
  int n_modes = -1;            ///< modal: the lowest this many modes (rigid ones included); −1 all
  double damping_ratio = 0.0;  ///< ζ of every flexible mode
};

/// The complex response U (solved coordinates) to one error component at circular frequency
/// ω (rad/s): direct LU of K − ω²M + iωC, C = M Φ diag(2ζω_r) Φᵀ M, or modal expansion.
Eigen::VectorXcd harmonic_response(const System& system, const ModalResult& modes,
                                   const ErrorComponent& component, double omega,
                                   const ResponseOptions& options);

/// The complex value of `output` for the response `u` (solved coordinates) to `component` at ω.
std::complex<double> output_value(const System& system, const Output& output,
                                  const ErrorComponent& component, const Eigen::VectorXcd& u,
                                  double omega);

/// |Y(x)| of every output at every x (Hz), f_c = frequency_ratio_c · x: components of the same
/// harmonic at the same frequency add coherently (meshes excited together, phases matter);
/// different harmonics add in power, as the paper's incoherent harmonics, and so do different
/// frequencies: |Y| = sqrt(Σ_{k,f} |Σ_{c of harmonic k at f} Y_c|²). outputs × points.
Eigen::MatrixXd response_magnitudes(const System& system, const ModalResult& modes,
                                    const std::vector<ErrorComponent>& components,
                                    const std::vector<Output>& outputs, const Eigen::VectorXd& x_hz,
                                    const ResponseOptions& options);

/// Σ |Y|² of every output (row) at every point (column), row-major so that each output's row is
/// contiguous.
using SquaredMagnitudes = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The squares Σ |Y|² of response_magnitudes(), what peaks and band powers are taken from.
SquaredMagnitudes response_squared_magnitudes(const System& system, const ModalResult& modes,
                                              const std::vector<ErrorComponent>& components,
                                              const std::vector<Output>& outputs, const Eigen::VectorXd& x_hz,
                                              const ResponseOptions& options);

/// The probes of a modal response in solved coordinates, n_dofs × (outputs + components): the
/// row g_o of each output (output = factor(ω) g_o · U + its direct term), then the force F_c
/// of each component's unit error.
Eigen::MatrixXd response_probes(const System& system, const std::vector<ErrorComponent>& components,
                                const std::vector<Output>& outputs);

/// The squares of response_magnitudes() by modes, from what it needs of them: the flexible
/// modes' ω (rad/s) and the projections φ_rᵀ p of the probes on their mass-normalised shapes
/// (modes × probes, the columns as response_probes() orders them). A sweep that updates its
/// modes by rank one (docs/benchmarks.md) has the projections without the shapes.
SquaredMagnitudes modal_squared_magnitudes(const System& system, const Eigen::VectorXd& omega,
                                           const Eigen::MatrixXd& projections,
                                           const std::vector<ErrorComponent>& components,
                                           const std::vector<Output>& outputs, const Eigen::VectorXd& x_hz, double zeta);

/// ∫ k |δ|² dx over the grid by the trapezoidal rule: the mesh power P_m,i of the paper
/// in N·m·Hz = W, with |δ| the incoherent magnitude at each x.
double band_power(const Eigen::VectorXd& x_hz, const Eigen::VectorXd& delta_magnitude, double stiffness);
/// The same from |δ|² at each x.
double band_power_of_squares(const Eigen::VectorXd& x_hz, const Eigen::Ref<const Eigen::RowVectorXd>& delta_squared,
                             double stiffness);

/// What one forced-response run of a scene asks for (`gearvib response`).
struct ResponseRequest {
  Axis axis = Axis::mesh_frequency;
  Eigen::VectorXd x_hz;             ///< the x grid, Hz, ascending
  int excite = -1;                  ///< mesh (0-based) excited alone; −1 all
  std::vector<int> harmonics;       ///< only these harmonics; empty all
  bool unit_error = false;          ///< 1 m errors (phases kept), harmonic 1 on meshes without tables
  std::vector<std::string> outputs; ///< parse_output() specs; empty: force:I of every mesh
  ResponseOptions options;          ///< method, modes kept, damping ratio
};

/// A flexible mode that holds mesh strain energy: a mode that transmission error excites, and
/// that a forced response should reach.
struct MeshMode {
  int mode = 0;             ///< among all modes, rigid-body modes counted (0-based)
  double hz = 0.0;
  double mesh_share = 0.0;  ///< of its strain energy in the meshes, all meshes together
};

/// The flexible modes holding at least `min_share` of their strain energy in the meshes.
std::vector<MeshMode> mesh_modes(const System& system, const ModalResult& modes, double min_share = 0.05);

/// The modes of `candidates` that no component excites over x in [x_from, x_to] (a component
/// excites at frequency_ratio · x).
std::vector<MeshMode> modes_outside(const std::vector<MeshMode>& candidates, const std::vector<ErrorComponent>& components,
                                    double x_from, double x_to);

/// Where on the x axis an error component excites a mesh mode: x = the mode's frequency over
/// the component's frequency_ratio.
struct Resonance {
  int mode = 0;       ///< rigid-body modes counted (0-based)
  double x_hz = 0.0;  ///< on the response's x axis
  int harmonic = 1;   ///< k of the exciting component
  int mesh = 0;       ///< its mesh, 0-based
};

/// The resonances of `candidates` with `components` inside [x_from, x_to], by x; a mode met at
/// one x by several components once (the lowest mesh and harmonic).
std::vector<Resonance> resonances(const std::vector<MeshMode>& candidates, const std::vector<ErrorComponent>& components,
                                  double x_from, double x_to);

/// The x up to which a response of `scene` (with `request`'s axis, excited meshes, harmonics and
/// unit errors; its x grid unused) runs to reach every mesh mode with 20 % to spare, rounded up
/// to 100 Hz and at least `floor_hz`. Throws as response_curves() does for a bad request.
double response_reach(const Scene& scene, const ResponseRequest& request, double floor_hz);

/// The response of a scene: every output's magnitude with its peak, and every mesh's power.
struct ResponseCurves {
  System system;
  ModalResult modes;               ///< its status says whether the curves exist (not failed)
  int n_components = 0;            ///< error components exciting the model
  std::vector<Output> outputs;     ///< as requested
  Eigen::MatrixXd magnitude;       ///< outputs × x, |Y|
  std::vector<double> peak;        ///< per output: max |Y|
  std::vector<int> peak_at;        ///< per output: its x index
  std::vector<double> mesh_power;  ///< per mesh: band_power() of δ_i over the x range, W
  double total_power = 0.0;        ///< W
  /// The mesh modes (mesh_modes()) that the x range does not reach.
  std::vector<MeshMode> outside;
  /// Where the x range meets the mesh modes (resonances()): the marks of a plot.
  std::vector<Resonance> resonances;
};

/// The x grid of a response: `points` values from `from_hz` to `to_hz`, or, when `step_hz` > 0,
/// every `step_hz` from `from_hz` up to `to_hz`. Throws io::InputError for from ≤ 0, to ≤ from or
/// fewer than 2 (more than 1e7) points; its message calls the three values by `names` (the
/// flags or keywords that set them: `--from`, `--to`, `--points`).
Eigen::VectorXd frequency_grid(double from_hz, double to_hz, int points, double step_hz,
                               const std::array<std::string, 3>& names);

/// Solves the modes of `scene` and its response to `request`. Throws io::InputError naming the
/// request field (`ResponseRequest::excite`, `ResponseRequest::outputs`,
/// `ResponseRequest::unit_error` when nothing excites the model, `ResponseOptions::damping_ratio`)
/// for a request the scene cannot answer; a failed modal solve is the status of `modes`.
ResponseCurves response_curves(const Scene& scene, const ResponseRequest& request);

}  // namespace gearvib::lumped
