// Forced response: closed form, direct against modal, reciprocity, static limit, the power
// integral and sweeps (periodicity, tracking through a crossing, fast paths).
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/response.hpp"
#include "gearvib/lumped/scene_path.hpp"
#include "gearvib/lumped/sweep.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace gearvib::lumped {
namespace {

Scene example(const std::string& name) {
  return io::read_scene(std::string(GEARVIB_SOURCE_DIR) + "/scenes/" + name);
}

ErrorComponent unit_component(int mesh, double phase = 0.0) {
  ErrorComponent c;
  c.mesh = mesh;
  c.amplitude = std::polar(1e-6, phase);
  return c;
}

TEST(Response, SingleMeshMatchesTheOneDegreeOfFreedomClosedForm) {
  // One spur pair on stiff bearings, engine and load free: the only mode the error excites is
  // the mesh's torsional mode, ω_n² = k (r_bp²/I_p + r_bg²/I_g). With x = δ − e the pitch-line
  // deflection, x = −ω_n² e / (ω_n² − ω² + 2iζω_nω), and F_m = k (x + e).
  Scene s = test::generic_scene(1);
  s.engine.torsional_stiffness = s.load.torsional_stiffness = 0.0;
  // Bearings 1e18 N/m under 1e5 kg bodies: the centres move by k_m/k_b = 4e-10 of the mesh
  // deflection, which near resonance the 1/(2ζ) amplification turns into ~1e-8.
  s.meshes[0].pinion = test::point_body(0.045, 1e5, 2e-3, 1e-3, 1e18);
  s.meshes[0].gear = test::point_body(0.0675, 1e5, 5e-3, 2e-3, 1e18);
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  const double cp = std::cos(20.0 * M_PI / 180.0);
  const double wn = std::sqrt(4e8 * (std::pow(0.045 * cp, 2) / 2e-3 + std::pow(0.0675 * cp, 2) / 5e-3));
  const double zeta = 0.03;
  ResponseOptions o;
  o.damping_ratio = zeta;
  const Output force = parse_output(system, "force:1");
  for (ResponseMethod method : {ResponseMethod::modal, ResponseMethod::direct}) {
    o.method = method;
    for (double ratio : {0.1, 0.7, 0.98, 1.0, 1.3, 4.0}) {
      const double w = ratio * wn;
      const std::complex<double> e = 1e-6;
      const std::complex<double> x = -wn * wn * e / std::complex<double>(wn * wn - w * w, 2.0 * zeta * wn * w);
      const std::complex<double> expected = 4e8 * (x + e);
      const auto c = unit_component(0);
      const std::complex<double> got = output_value(system, force, c, harmonic_response(system, modes, c, w, o), w);
      EXPECT_NEAR(std::abs(got - expected), 0.0, 1e-6 * std::abs(expected)) << "omega/omega_n = " << ratio;
    }
  }
}

TEST(Response, DirectAndModalAgreeWithAllModes) {
  for (const char* name : {"n3_trihelical.toml", "n3_mixed_shafts.toml", "n2_dual_mesh.toml"}) {
    const Scene s = example(name);
    const System system = assemble(make_gear_train(s));
    const ModalResult modes = solve_modes(system);
    std::vector<Output> outputs;
    for (int i = 1; i <= s.n_meshes(); ++i) outputs.push_back(parse_output(system, "force:" + std::to_string(i)));
    outputs.push_back(parse_output(system, "tangential_acc:gear" + std::to_string(s.n_meshes())));
    outputs.push_back(parse_output(system, "vel:pinion1.u_y"));
    outputs.push_back(parse_output(system, "disp:load.theta_x"));
    const auto components = error_components(s, Axis::mesh_frequency);
    ASSERT_FALSE(components.empty());
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(40, 50.0, 6000.0);
    ResponseOptions o;
    o.damping_ratio = 0.02;
    const Eigen::MatrixXd modal = response_magnitudes(system, modes, components, outputs, x, o);
    o.method = ResponseMethod::direct;
    const Eigen::MatrixXd direct = response_magnitudes(system, modes, components, outputs, x, o);
    const double error = ((modal - direct).cwiseAbs().array() / direct.cwiseAbs().array().max(1e-300)).maxCoeff();
    EXPECT_LT(error, 1e-9) << name;
  }
}

TEST(Response, OneHarmonicAtOneFrequencyAddsCoherentlyOthersInPower) {
  // Unity-ratio n = 2: e_1,1 and e_2,1 excite at the same frequency and superpose (phase
  // matters); different harmonics add in power.
  const Scene s = example("n2_dual_mesh.toml");
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  ResponseOptions o;
  o.damping_ratio = 0.02;
  const Output out = parse_output(system, "tangential_acc:gear2");
  const double f = 2300.0, w = 2.0 * M_PI * f;
  ErrorComponent a = unit_component(0), b = unit_component(1, 2.0), h2 = unit_component(0);
  h2.harmonic = 2;
  h2.frequency_ratio = 2.0;
  auto value = [&](const ErrorComponent& c, double omega) {
    return output_value(system, out, c, harmonic_response(system, modes, c, omega, o), omega);
  };
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, f);
  for (ResponseMethod method : {ResponseMethod::modal, ResponseMethod::direct}) {
    o.method = method;
    const double coherent = std::abs(value(a, w) + value(b, w));
    EXPECT_NEAR(response_magnitudes(system, modes, {a, b}, {out}, x, o)(0, 0), coherent, 1e-9 * coherent);
    const double in_power = std::sqrt(std::norm(value(a, w)) + std::norm(value(h2, 2.0 * w)));
    EXPECT_NEAR(response_magnitudes(system, modes, {a, h2}, {out}, x, o)(0, 0), in_power, 1e-9 * in_power);
    // Harmonic 2 of mesh 2 put at the same frequency as harmonic 1 of mesh 1 (as on the
    // excitation axis): still different harmonics, still added in power.
    ErrorComponent b2 = b;
    b2.harmonic = 2;
    const double harmonics = std::sqrt(std::norm(value(a, w)) + std::norm(value(b2, w)));
    EXPECT_NEAR(response_magnitudes(system, modes, {a, b2}, {out}, x, o)(0, 0), harmonics, 1e-9 * harmonics);
  }
}

TEST(Response, TransferIsReciprocal) {
  // The dynamic stiffness is symmetric, so the pitch-line response of mesh j to a unit force
  // along mesh i equals that of mesh i to a unit force along mesh j.
  const Scene s = example("n3_mixed_shafts.toml");
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  for (ResponseMethod method : {ResponseMethod::modal, ResponseMethod::direct}) {
    ResponseOptions o;
    o.method = method;
    o.damping_ratio = 0.02;
    for (double w : {2.0 * M_PI * 700.0, 2.0 * M_PI * 2300.0}) {
      auto transfer = [&](int from, int to) {
        const auto c = unit_component(from);
        const auto u = harmonic_response(system, modes, c, w, o);
        const std::complex<double> delta = output_value(system, parse_output(system, "delta:" + std::to_string(to + 1)), c, u, w);
        const std::complex<double> pitch_line = delta - (from == to ? c.amplitude : 0.0);
        return pitch_line / (-system.mesh_stiffness[from] * c.amplitude);
      };
      for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
          EXPECT_NEAR(std::abs(transfer(i, j) - transfer(j, i)), 0.0, 1e-9 * std::abs(transfer(i, j)));
    }
  }
}

TEST(Response, StaticLimitIsTheStiffnessSolution) {
  // Ground the train torsionally (a spring on the engine) and give every body tilt bearings:
  // no rigid-body mode is left, and as ω → 0 the response tends to K⁻¹F.
  Scene s = example("n3_trihelical.toml");
  for (auto& m : s.meshes) m.pinion.bearing.tilt = m.gear.bearing.tilt = {1e6, 1e6};
  System system = assemble(make_gear_train(s));
  system.stiffness(0, 0) += 1e4;
  ModalOptions mo;
  mo.check_null_space = false;  // the extra ground spring is not in the constraint rows
  const ModalResult modes = solve_modes(system, mo);
  ASSERT_EQ(modes.n_rigid, 0);
  const auto c = unit_component(1);
  const Eigen::VectorXd F = -system.mesh_stiffness[1] * (system.expansion.transpose() * full_mesh_vector(system, 1)) * 1e-6;
  const Eigen::VectorXd u_static = system.stiffness.ldlt().solve(F);
  for (ResponseMethod method : {ResponseMethod::modal, ResponseMethod::direct}) {
    ResponseOptions o;
    o.method = method;
    o.damping_ratio = 0.02;
    const Eigen::VectorXcd u = harmonic_response(system, modes, c, 1e-3, o);
    EXPECT_LT((u.real() - u_static).norm(), 1e-8 * u_static.norm());
    EXPECT_LT(u.imag().norm(), 1e-6 * u_static.norm());
  }
}

TEST(Response, BandPowerIsTheTrapezoidOfKDeltaSquared) {
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(2001, 1000.0, 3000.0);
  // δ = x: ∫ k x² dx = k (b³ − a³)/3, trapezoid error k (b − a) h² / 6 · (second derivative 2)/2.
  const double exact = 3.0 * (27e9 - 1e9) / 3.0, h = 1.0;
  EXPECT_NEAR(band_power(x, x, 3.0), exact, 3.0 * 2000.0 * h * h / 6.0 * 1.0001);
  // On a response curve: equal to a trapezoid summed by hand.
  const Scene s = example("n2_dual_mesh.toml");
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  ResponseOptions o;
  o.damping_ratio = 0.02;
  const Eigen::VectorXd band = Eigen::VectorXd::LinSpaced(501, 1000.0, 3000.0);
  const Eigen::VectorXd d = response_magnitudes(system, modes, error_components(s, Axis::mesh_frequency),
                                                {parse_output(system, "delta:1")}, band, o).row(0).transpose();
  double sum = 0.0;
  for (int p = 1; p < band.size(); ++p) sum += (band(p) - band(p - 1)) * (d(p) * d(p) + d(p - 1) * d(p - 1)) / 2.0;
  EXPECT_NEAR(band_power(band, d, 4e8), 4e8 * sum, 1e-12 * 4e8 * sum);
}

TEST(Response, MeshFrequencyRatiosFollowTheTeeth) {
  const Scene s = example("n3_trihelical.toml");  // 25/30, 24/32, 24/30
  const auto r = mesh_frequency_ratios(s);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_DOUBLE_EQ(r[0], 1.0);
  EXPECT_NEAR(r[1], 24.0 / 25.0 * 25.0 / 30.0, 1e-15);
  EXPECT_NEAR(r[2], 24.0 / 25.0 * 25.0 / 30.0 * 24.0 / 32.0, 1e-15);
}

TEST(Sweep, PositionAngleIsPeriodicAndTheFastPathMatchesARebuild) {
  const Scene s = example("n3_trihelical.toml");
  SweepOptions o;
  o.parameters = {{"mesh[3].position_angle", {40.0, 400.0}}};
  o.measures = {"peak_force:1", "peak_force:3", "power:2", "power"};
  o.unit_error = true;
  o.band_step = 5.0;
  const SweepResult r = sweep(s, o);
  ASSERT_EQ(r.n_failed, 0);
  for (int c = 1; c < r.table.cols(); ++c) EXPECT_NEAR(r.table(0, c), r.table(1, c), 1e-9 * std::abs(r.table(0, c)));
  // The same points through a full model rebuild (a key that is not a mesh key, left as is).
  o.parameters = {{"mesh[3].position_angle", {40.0}}, {"countershaft[1].length", {s.countershafts[0].length}}};
  const SweepResult rebuilt = sweep(s, o);
  for (int c = 1; c < r.table.cols(); ++c)
    EXPECT_NEAR(rebuilt.table(0, c + 1), r.table(0, c), 1e-9 * std::abs(r.table(0, c)));
}

// Each point's modes by a rank-one update of the modes without the inner parameter's mesh
// spring, against a dense solve of every point: the same table to rounding.
TEST(Sweep, RankOneUpdatesGiveTheDenseSolvesValues) {
  struct Case {
    std::string scene;
    std::vector<SweepParameter> parameters;
    Axis axis;
  };
  const std::vector<Case> cases = {
      {"n3_trihelical.toml",
       {{"mesh[2].position_angle", parse_range("0:360:30")}, {"mesh[3].position_angle", parse_range("0:360:30")}},
       Axis::excitation},
      // each mesh at its own mesh frequency and every harmonic of the errors: several receptance sets
      {"n3_trihelical.toml", {{"mesh[1].stiffness", parse_range("2e8:8e8:1e8")}}, Axis::mesh_frequency},
      {"n2_dual_mesh.toml",
       {{"mesh[1].pressure_angle", parse_range("16:24:4")}, {"mesh[2].position_angle", parse_range("0:350:25")}},
       Axis::excitation},
  };
  for (const Case& c : cases) {
    const Scene s = example(c.scene);
    SweepOptions o;
    o.parameters = c.parameters;
    o.measures = {"peak_force:1", "power:2", "power", "peak:acc:gear1.theta_x"};
    // sorted frequencies in 2-D (a 1-D sweep tracks them by shape, and so solves densely)
    if (c.parameters.size() == 2) o.measures.push_back("frequencies");
    o.unit_error = true;
    o.axis = c.axis;
    o.band_from = 200.0;
    o.band_to = 6000.0;
    o.band_step = 5.0;
    const SweepResult updated = sweep(s, o);
    o.rank_one_updates = false;
    const SweepResult dense = sweep(s, o);
    const std::string what = c.scene + " " + c.parameters.back().path;
    ASSERT_EQ(updated.n_failed, 0) << what << ": " << updated.first_failure;
    ASSERT_EQ(dense.n_failed, 0) << what;
    EXPECT_EQ(updated.modal_updates, updated.table.rows()) << what << ": every point by an update";
    EXPECT_EQ(dense.modal_updates, 0) << what;
    ASSERT_EQ(updated.columns, dense.columns);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < dense.table.size(); ++i)
      worst = std::max(worst, std::abs(updated.table.data()[i] - dense.table.data()[i]) /
                                  std::max(std::abs(dense.table.data()[i]), 1e-300));
    EXPECT_LT(worst, 1e-9) << what;
  }
}

TEST(Sweep, TracksAModeThroughACrossing) {
  // Spur gears: axial modes are decoupled from torsion. As the engine coupling stiffens, the
  // engine's torsional mode rises through an axial mode: sorted frequencies swap curves at the
  // crossing, tracked ones keep the axial mode on one constant curve.
  Scene s = example("n1_spur_pair.toml");
  SweepOptions o;
  o.parameters = {{"engine.torsional_stiffness", parse_range("1e3:2e5:1e3")}};
  o.measures = {"frequencies"};
  const SweepResult r = sweep(s, o);
  ASSERT_EQ(r.n_failed, 0);
  const System system = assemble(make_gear_train(s));
  const ModalResult modes = solve_modes(system);
  const double axial = modes.frequencies_hz(7);  // n1 example: mode 8 is axial at 1061.68 Hz
  int constant = 0;
  for (int c = 1; c < r.table.cols(); ++c) {
    const Eigen::VectorXd col = r.table.col(c);
    if ((col.array() - axial).abs().maxCoeff() < 1e-6 * axial) ++constant;
  }
  EXPECT_EQ(constant, 1) << "the axial mode on one tracked curve";
  // The engine mode really does cross it: some tracked curve goes from below to above.
  bool crossed = false;
  for (int c = 1; c < r.table.cols(); ++c)
    crossed |= r.table(0, c) < axial && r.table(r.table.rows() - 1, c) > axial;
  EXPECT_TRUE(crossed);
}

TEST(Sweep, RejectsBadKeysAndRanges) {
  const Scene s = example("n3_trihelical.toml");
  EXPECT_THROW(scene_key(s, "mesh[4].position_angle"), std::invalid_argument);
  EXPECT_THROW(scene_key(s, "mesh[1].stifness"), std::invalid_argument);
  EXPECT_EQ(scene_key(s, "mesh[2].position_angle").kind, ChangeKind::meshes);
  EXPECT_EQ(scene_key(s, "mesh[2].transmission_error[1].phase").kind, ChangeKind::forcing);
  EXPECT_EQ(scene_key(s, "countershaft[2].diameter").kind, ChangeKind::model);
  EXPECT_THROW(parse_range("0:360:-1"), std::invalid_argument);
  EXPECT_THROW(parse_range("0:360"), std::invalid_argument);
  EXPECT_EQ(parse_range("0:360:1").size(), 361u);
  EXPECT_EQ(parse_range("5").size(), 1u);
}

}  // namespace
}  // namespace gearvib::lumped
