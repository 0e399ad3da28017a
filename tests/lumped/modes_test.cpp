// Natural frequencies and modes of the lumped model against closed forms, a second model of
// the same physics, symmetries, and the invariants every solve must meet.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace gearvib::lumped {
namespace {

using test::generic_scene;
using test::point_body;

// Invariants of every dense solve: the eigensolver is backward stable, so residuals and
// M-orthogonality stay within a few hundred ε for these well-scaled models.
constexpr double kInvariantTol = 1e-12;

ModalResult solve(const Scene& scene, System* out = nullptr) {
  const System system = assemble(make_gear_train(scene));
  ModalResult r = solve_modes(system);
  EXPECT_EQ(r.status, Status::success) << r.message;
  EXPECT_LT(r.max_residual, kInvariantTol);
  EXPECT_LT(r.orthogonality_error, kInvariantTol);
  if (out) *out = system;
  return r;
}

double nearest(const ModalResult& r, double f) {
  double best = 0.0;
  for (int k = 0; k < r.n_modes(); ++k)
    if (std::abs(r.frequencies_hz(k) - f) < std::abs(best - f)) best = r.frequencies_hz(k);
  return best;
}

Scene example(const std::string& name) {
  return io::read_scene(std::string(GEARVIB_SOURCE_DIR) + "/scenes/" + name);
}

TEST(Modes, DimensionsFollowTheShaftModels) {
  for (int n : {1, 2, 3, 7}) {
    test::SceneOptions o;
    const int full = 12 * n + 2;
    EXPECT_EQ(assemble(make_gear_train(generic_scene(n, o))).n_dofs(), full);
    o.shaft_model = ShaftModel::rigid;
    EXPECT_EQ(assemble(make_gear_train(generic_scene(n, o))).n_dofs(), full - 4 * (n - 1));
    o.shaft_model = ShaftModel::timoshenko;
    o.elements = 3;
    const System s = assemble(make_gear_train(generic_scene(n, o)));
    EXPECT_EQ(s.n_dofs(), full + 12 * (n - 1));
    EXPECT_EQ(s.n_full_dofs(), s.n_dofs());
  }
  Scene mixed = generic_scene(4);
  mixed.countershafts[1].model = ShaftModel::rigid;
  const System s = assemble(make_gear_train(mixed));
  EXPECT_EQ(s.n_dofs(), 12 * 4 + 2 - 4);
  EXPECT_EQ(s.n_full_dofs(), 12 * 4 + 2);
  EXPECT_EQ(s.coordinates.front().label, "engine.theta_x");
  EXPECT_EQ(s.coordinates.back().label, "load.theta_x");
  EXPECT_EQ(s.coordinates[1].label, "pinion1.u_x");
  EXPECT_TRUE(std::any_of(s.coordinates.begin(), s.coordinates.end(),
                          [](const Coordinate& c) { return c.label == "countershaft2.theta_y"; }));
}

TEST(Modes, SingleSpurMeshInTorsionMatchesClosedForm) {
  // Stiff bearings leave pure torsion: ω² = k_m (r_bp²/I_p + r_bg²/I_g), r_b = r cos φ.
  Scene s = generic_scene(1);
  s.engine.torsional_stiffness = 0.0;  // engine and load decouple as free rotors
  s.load.torsional_stiffness = 0.0;
  const double kb = 1e16;  // the translational coupling shifts ω by O(k_m / k_b) = 4e-8
  s.meshes[0].pinion = point_body(0.045, 1.0, 2e-3, 1e-3, kb);
  s.meshes[0].gear = point_body(0.0675, 2.0, 5e-3, 2e-3, kb);
  const ModalResult r = solve(s);
  const double rb_p = 0.045 * std::cos(20.0 * M_PI / 180.0);
  const double rb_g = 0.0675 * std::cos(20.0 * M_PI / 180.0);
  const double f = std::sqrt(4e8 * (rb_p * rb_p / 2e-3 + rb_g * rb_g / 5e-3)) / (2.0 * M_PI);
  EXPECT_NEAR(nearest(r, f), f, 1e-6 * f);
  // Engine, load, rigid rolling and the four free tilts (a spur mesh has no tilt stiffness).
  EXPECT_EQ(r.n_rigid, 7);
}

TEST(Modes, UnityRatioDualMeshWithRigidShaftMatchesClosedForm) {
  // Three torsional inertias I – 2I – I on springs k_t = k_m r_b²: ω² = 0, k_t/I, 2k_t/I.
  Scene s = generic_scene(2);
  s.engine.torsional_stiffness = s.load.torsional_stiffness = 0.0;
  const double I = 4e-3, r = 0.05;
  for (auto& m : s.meshes) {
    m.position_angle = 0.0;
    // Heavy bodies on stiff bearings: translations stay still while the spectrum stays narrow.
    m.pinion = point_body(r, 1e6, I, 1.0, 1e16);
    m.gear = point_body(r, 1e6, I, 1.0, 1e16);
  }
  auto& shaft = s.countershafts[0];
  shaft.model = ShaftModel::rigid;
  shaft.material = Material{1e20, 0.3, 1e-6};  // torsionally rigid and massless
  const ModalResult res = solve(s);
  const double rb = r * std::cos(20.0 * M_PI / 180.0);
  const double kt = 4e8 * rb * rb;
  for (double omega2 : {kt / I, 2.0 * kt / I}) {
    const double f = std::sqrt(omega2) / (2.0 * M_PI);
    EXPECT_NEAR(nearest(res, f), f, 1e-6 * f);
  }
  // Engine, load, train rotation, free tilts of pinion 1 and gear 2.
  EXPECT_EQ(res.n_rigid, 7);
}

TEST(Modes, EngineAndLoadOnTheirCouplingsMatchClosedForm) {
  // Gear bodies a million times heavier than engine and load hold still: the engine and the
  // load each swing on their own coupling, ω² = k/I.
  Scene s = generic_scene(2);
  for (auto& m : s.meshes) {
    m.pinion = point_body(0.05, 1e6, 1e6, 1e6, 1e9);
    m.gear = point_body(0.05, 1e6, 1e6, 1e6, 1e9);
  }
  s.engine = {0.02, 3.0e3};
  s.load = {0.5, 1.2e4};
  const ModalResult r = solve(s);
  for (double omega2 : {3.0e3 / 0.02, 1.2e4 / 0.5}) {
    const double f = std::sqrt(omega2) / (2.0 * M_PI);
    EXPECT_NEAR(nearest(r, f), f, 1e-6 * f);  // the bodies' motion shifts ω² by I/I_body = 2e-8
  }
}

TEST(Modes, RigidBodyCountsOnKnownScenes) {
  EXPECT_EQ(solve(example("n2_dual_mesh.toml")).n_rigid, 5);
  EXPECT_EQ(solve(example("n3_trihelical.toml")).n_rigid, 5);
  Scene s = generic_scene(3, {ShaftModel::timoshenko, 20.0});
  for (auto& m : s.meshes) m.pinion.bearing.tilt = m.gear.bearing.tilt = {1e6, 1e6};
  EXPECT_EQ(solve(s).n_rigid, 1);  // only the rotation of the whole train
  s.engine.torsional_stiffness = 0.0;
  EXPECT_EQ(solve(s).n_rigid, 2);  // and the engine alone
  // Without axial bearings each of the 4 shaft lines gains one axial freedom: spur meshes do
  // not feel u_x, and a helical pair slides axially while it turns (a screw motion).
  for (auto& m : s.meshes) m.pinion.bearing.x = m.gear.bearing.x = 0.0;
  EXPECT_EQ(solve(s).n_rigid, 2 + 4);
  for (auto& m : s.meshes) m.helix_angle = 0.0;
  EXPECT_EQ(solve(s).n_rigid, 2 + 4);
}

void expect_same_frequencies(const ModalResult& a, const ModalResult& b) {
  ASSERT_EQ(a.n_modes(), b.n_modes());
  ASSERT_EQ(a.n_rigid, b.n_rigid);
  for (int k = 0; k < a.n_modes(); ++k)
    EXPECT_NEAR(a.frequencies_hz(k), b.frequencies_hz(k), 1e-9 * a.frequencies_hz(k)) << "mode " << k;
}

Scene flipped(Scene s) {
  for (auto& m : s.meshes) m.rotation = m.rotation == Rotation::cw ? Rotation::ccw : Rotation::cw;
  return s;
}

TEST(Modes, MirroredRotationGivesTheSameFrequencies) {
  // The paper: γ1 = 1 (γ2 = −1) and γ1 = −1 (γ2 = 1) give the same modes on the symmetric
  // unity-ratio n = 2 system (spur, every β = 0: the mirror image through the X–Y plane).
  const Scene a = example("n2_dual_mesh.toml");
  expect_same_frequencies(solve(a), solve(flipped(a)));
}

TEST(Modes, MirrorImageThroughTheXYPlaneHasTheSameFrequencies) {
  // Mirroring z → −z turns cw into ccw, β into −β and a right-handed helix into a left-handed
  // one, and leaves shafts along X as they are: (γ, β, ψ) → (−γ, −β, −ψ) keeps every frequency.
  Scene s = generic_scene(3, {ShaftModel::timoshenko, 18.0, 35.0});
  s.meshes[1].helix_angle = -12.0;
  s.meshes[2].position_angle = 110.0;
  s.countershafts[1].model = ShaftModel::rigid;
  Scene mirror = flipped(s);
  for (auto& m : mirror.meshes) {
    m.position_angle = -m.position_angle;
    m.helix_angle = -m.helix_angle;
  }
  const ModalResult original = solve(s);
  expect_same_frequencies(original, solve(mirror));
  // Reversing the rotation alone is not a symmetry of a helical train off the plane: the paper
  // notes that helical gears make the response depend on the rotation direction.
  const ModalResult reversed = solve(flipped(s));
  double largest = 0.0;
  for (int k = original.n_rigid; k < original.n_modes(); ++k)
    largest = std::max(largest, std::abs(original.frequencies_hz(k) - reversed.frequencies_hz(k)) /
                                    original.frequencies_hz(k));
  EXPECT_GT(largest, 1e-4);
}

TEST(Modes, PositionAngleIsPeriodic) {
  Scene a = generic_scene(3, {ShaftModel::rigid, 15.0});
  Scene b = a;
  a.meshes[2].position_angle = 40.0;
  b.meshes[2].position_angle = 400.0;
  const ModalResult ra = solve(a), rb = solve(b);
  for (int k = 0; k < ra.n_modes(); ++k)
    EXPECT_NEAR(ra.frequencies_hz(k), rb.frequencies_hz(k), 1e-9 * ra.frequencies_hz(k) + 1e-9);
}

TEST(Modes, QuasiRigidShaftIsTheLimitOfAStiffTimoshenkoShaft) {
  // The transformation T of eqs. (7–8) against the flexible model with a shaft 1e6 times
  // stiffer in bending and shear: the same kinetic energy (M^R = TᵀMT), bending locked.
  Scene rigid = example("n3_trihelical.toml");
  Scene stiff = with_shaft_model(rigid, ShaftModel::timoshenko);
  for (auto& shaft : stiff.countershafts) {
    shaft.material = Material{2.06e17, 0.3, 7850.0};
  }
  // Axial and torsional stiffness must stay those of steel in both: give the rigid model the
  // same (stiff) material, whose E only enters its EA/L and GJ/L.
  for (auto& shaft : rigid.countershafts) shaft.material = Material{2.06e17, 0.3, 7850.0};
  const ModalResult rr = solve(rigid), rs = solve(stiff);
  ASSERT_EQ(rr.n_rigid, rs.n_rigid);
  // Below 100 kHz: the stiff shaft's own bending modes and the very stiff axial and torsional
  // modes of both lie far above.
  int compared = 0;
  for (int k = 0; k < rr.n_modes() && rr.frequencies_hz(k) < 1e5; ++k, ++compared)
    EXPECT_NEAR(rs.frequencies_hz(k), rr.frequencies_hz(k), 1e-5 * rr.frequencies_hz(k)) << k;
  EXPECT_GE(compared, 25);
  EXPECT_GE(rs.frequencies_hz(compared), 1e5);
}

/// Lowest bending frequency (rad/s) of a pinned-pinned Timoshenko beam, from the exact
/// frequency equation (κAG k² − ρAω²)(EI k² + κAG − ρIω²) = (κAG k)², k = π/L.
double pinned_timoshenko(double E, double nu, double rho, double radius, double L) {
  const BeamSection s = circular_section(E, nu, radius, 0.0);
  const double k = M_PI / L, kag = s.shear_coefficient * s.shear_modulus * s.area;
  const double ra = rho * s.area, ri = rho * s.second_moment;
  const double P = kag * k * k, Q = E * s.second_moment * k * k + kag;
  const double a = ra * ri, b = P * ri + Q * ra, c = kag * E * s.second_moment * std::pow(k, 4);
  return std::sqrt(2.0 * c / (b + std::sqrt(b * b - 4.0 * a * c)));
}

TEST(Modes, CounterShaftBendingConvergesAsElementsGrow) {
  // Counter-shaft 1 m long, 20 mm thick, pinned at both ends by stiff bearings on nearly
  // massless gears: its first bending frequency tends to the Timoshenko pinned-pinned value.
  Scene s = generic_scene(2);
  s.engine.torsional_stiffness = s.load.torsional_stiffness = 0.0;
  s.meshes[0].gear = point_body(0.05, 1e-3, 1e-7, 1e-7, 1e10);
  s.meshes[1].pinion = point_body(0.05, 1e-3, 1e-7, 1e-7, 1e10);
  s.countershafts[0].length = 1.0;
  s.countershafts[0].diameter = 0.02;
  const double exact = pinned_timoshenko(2.06e11, 0.3, 7850.0, 0.01, 1.0) / (2.0 * M_PI);
  double previous = 1.0;
  for (int k : {2, 4, 8, 16, 32}) {
    s.countershafts[0].elements = k;
    const double error = std::abs(nearest(solve(s), exact) - exact) / exact;
    EXPECT_LT(error, previous) << k << " elements";
    previous = error;
  }
  EXPECT_LT(previous, 1e-3);  // lumped masses converge as O(1/k²)
}

TEST(Modes, ShapesAreMassNormalisedAndReducedMassIsDiagonal) {
  System system;
  const ModalResult r = solve(example("n3_mixed_shafts.toml"), &system);
  const Eigen::MatrixXd gram = r.shapes.transpose() * system.mass.asDiagonal() * r.shapes;
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(r.n_modes(), r.n_modes())).cwiseAbs().maxCoeff(), 1e-12);
  // One rigid counter-shaft (−4) and three inner nodes of the 4-element one (+18).
  const Scene scene = example("n3_mixed_shafts.toml");
  const GearTrain train = make_gear_train(scene);
  EXPECT_EQ(train.n_rigid_shafts(), 1);
  EXPECT_EQ(system.n_dofs(), 12 * 3 + 2 - 4 + 6 * 3);
}

TEST(Modes, ReportsFailureInsteadOfANumber) {
  System system = assemble(make_gear_train(generic_scene(2)));
  system.mass(3) = 0.0;
  EXPECT_EQ(solve_modes(system).status, Status::failed);
  system = assemble(make_gear_train(generic_scene(2)));
  system.stiffness(5, 5) = -1e12;  // not positive semi-definite
  const ModalResult r = solve_modes(system);
  EXPECT_EQ(r.status, Status::failed);
  EXPECT_NE(r.message.find("not positive semi-definite"), std::string::npos);
}

}  // namespace
}  // namespace gearvib::lumped
