// The FE model on stiff and extreme cases (docs/stability.md): every frequency must agree with an
// independent solve of the same assembled pencil to the digits the program claims
// (Solution::digits). The independent route is Rayleigh-quotient iteration in long double from
// each mode found, with a dense long double solve for the count of modes, where the solved
// coordinates allow (1,000), else the same solve at a second shift.
// Each case prints one line "FE-STABILITY | name | coordinates | modes | claimed | kept | reference | missed | seconds | route" that
// docs/stability.md tabulates. FeStabilityHeavy.* are the cases with 12,000–16,000 coordinates
// or 1500 modes: the sanitizer job (scripts/check-sanitizers.sh) leaves them to the Release run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <map>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <gtest/gtest.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/fem/model.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "fem_test_support.hpp"

namespace gearvib::test {
namespace {

/// A helical pair with bearings (every knob of the suite a parameter); lumped defaults otherwise.
struct PairSpec {
  double pinion_modulus = 2.06e11, gear_modulus = 2.06e11, poisson = 0.3;
  double mesh_stiffness = 4e8, bearing = 5e8;  // bearing 0: no bearings (free bodies)
  double engine_inertia = 0.05, load_inertia = 0.2;
  double face_width = 0.02, element_size = 0.02;
  int order = 1, curvature = 10;
};

std::string material(double e, double nu) {
  return "{ youngs_modulus = " + io::format_number(e) + ", poisson_ratio = " + io::format_number(nu) + ", density = 7850.0 }";
}

std::string pair_scene(const PairSpec& p) {
  const std::string bearing = p.bearing > 0.0 ? "  bearing = { x = " + io::format_number(p.bearing) + ", y = " +
                                                    io::format_number(p.bearing) + ", z = " + io::format_number(p.bearing) + " }\n"
                                              : "";
  return "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = " + io::format_number(p.poisson) + "\ndensity = 7850.0\n" +
         "[engine]\ninertia = " + io::format_number(p.engine_inertia) + "\ntorsional_stiffness = 2.0e3\n" +
         "[load]\ninertia = " + io::format_number(p.load_inertia) + "\ntorsional_stiffness = 2.0e3\n" +
         "[fem]\norder = " + std::to_string(p.order) + "\nelement_size = " + io::format_number(p.element_size) +
         "\ncurvature_elements = " + std::to_string(p.curvature) + "\n" +
         "[[mesh]]\nrotation = \"cw\"\npressure_angle = 20.0\nhelix_angle = 15.0\nstiffness = " +
         io::format_number(p.mesh_stiffness) + "\n" +
         "  [mesh.pinion]\n  teeth = 30\n  pitch_radius = 0.045\n  face_width = " + io::format_number(p.face_width) + "\n" +
         "  material = " + material(p.pinion_modulus, p.poisson) + "\n" + bearing +
         "  [mesh.gear]\n  teeth = 45\n  pitch_radius = 0.0675\n  face_width = " + io::format_number(p.face_width) + "\n" +
         "  bore_radius = 0.015\n  material = " + material(p.gear_modulus, p.poisson) + "\n" + bearing;
}

/// Two small spur pairs on a slender counter-shaft, L/d = 50.
std::string slender_shaft_scene() {
  std::string s = "[material]\nyoungs_modulus = 2.06e11\npoisson_ratio = 0.3\ndensity = 7850.0\n"
                  "[engine]\ninertia = 0.01\ntorsional_stiffness = 2.0e3\n[load]\ninertia = 0.01\ntorsional_stiffness = 2.0e3\n"
                  "[fem]\norder = 1\nelement_size = 0.01\ncurvature_elements = 12\n";
  for (const char* rotation : {"cw", "ccw"})
    s += std::string("[[mesh]]\nrotation = \"") + rotation + "\"\npressure_angle = 20.0\nstiffness = 2.0e8\n"
         "  [mesh.pinion]\n  teeth = 20\n  pitch_radius = 0.03\n  face_width = 0.01\n  bearing = { x = 1e8, y = 5e8, z = 5e8 }\n"
         "  [mesh.gear]\n  teeth = 20\n  pitch_radius = 0.03\n  face_width = 0.01\n  bore_radius = 0.005\n"
         "  bearing = { x = 1e8, y = 5e8, z = 5e8 }\n";
  return s + "[[countershaft]]\nlength = 0.5\ndiameter = 0.01\nmodel = \"timoshenko\"\n";
}

/// Up to this many solved coordinates the reference is a dense long double solve (about 4 s at
/// 1000 coordinates: x87 arithmetic).
constexpr int kDenseReference = 1000;

/// A free square bar along X of `n` cubes of side a, each cut into 24 tetrahedra through its
/// face and body centres: the mesh has the bar's four-fold symmetry about its axis, so its
/// bending modes come in pairs that are equal to rounding.
fem::MeshData symmetric_bar(int n, double a) {
  fem::MeshData mesh;
  mesh.source = "symmetric_bar";
  mesh.groups.push_back({1, "body"});
  std::map<std::array<int, 3>, int> index;  // on the half-side lattice
  const auto node = [&](int i, int j, int k) {
    const auto [it, added] = index.insert({{{i, j, k}}, mesh.n_nodes()});
    if (added) mesh.nodes.emplace_back(0.5 * a * i, 0.5 * a * (j - 1), 0.5 * a * (k - 1));
    return it->second;
  };
  for (int c = 0; c < n; ++c) {
    const int x0 = 2 * c, centre[3] = {x0 + 1, 1, 1};
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        // the face's centre and its four corners in order around it
        int f[3] = {centre[0], centre[1], centre[2]};
        f[axis] += side == 0 ? -1 : 1;
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int du[4] = {-1, 1, 1, -1}, dv[4] = {-1, -1, 1, 1};
        for (int e = 0; e < 4; ++e) {
          int p[3] = {f[0], f[1], f[2]}, q[3] = {f[0], f[1], f[2]};
          p[u] += du[e], p[v] += dv[e];
          q[u] += du[(e + 1) % 4], q[v] += dv[(e + 1) % 4];
          std::array<int, 4> cell = {{node(centre[0], centre[1], centre[2]), node(f[0], f[1], f[2]), node(p[0], p[1], p[2]),
                                      node(q[0], q[1], q[2])}};
          mesh.cells.push_back(cell);
          mesh.cell_group.push_back(0);
          if (fem::signed_volume(mesh, mesh.n_cells() - 1) < 0.0) std::swap(mesh.cells.back()[2], mesh.cells.back()[3]);
        }
      }
  }
  return mesh;
}

struct Outcome {
  double claimed = 16.0;  ///< least claimed digits over the flexible modes
  double kept = 16.0;     ///< least digits kept against the reference
  int missed = 0;         ///< reference eigenvalues below the highest mode found that it lacks
  double reference = 16.0;  ///< least digits of the reference itself over the flexible modes
};

void report(const std::string& name, const fem::Solution& s, const Outcome& o, double seconds, const char* route) {
  std::printf("FE-STABILITY | %s | %d | %d | %.1f | %.1f | %.1f | %d | %.2f | %s\n", name.c_str(), s.n_dofs, s.n_modes(), o.claimed,
              o.kept, o.reference, o.missed, seconds, route);
}

/// The reference of each mode: two Rayleigh-quotient iterations in long double from the mode
/// the program found, (K − ρM) y = Mx by a sparse LDLᵀ factorization in long double, and the
/// Rayleigh quotient of y in long double; its error estimate is the last step's change plus the
/// rounding of the quotient, u_ld √(row non-zeros) |y|ᵀ|K||y| / yᵀMy. Sparse products round
/// componentwise, so a stiff contrast (1e7 between two bodies) does not cost the reference
/// digits, as the normwise backward error of a dense solve (u ‖K‖) would.
Eigen::VectorXd refined_reference(const fem::Solution& s, Eigen::VectorXd& error) {
  using Long = long double;
  using LongSparse = Eigen::SparseMatrix<Long>;
  using LongVector = Eigen::Matrix<Long, Eigen::Dynamic, 1>;
  const LongSparse k = s.stiffness.cast<Long>(), m = s.mass.cast<Long>();
  const LongSparse k_abs = k.cwiseAbs();
  Eigen::Index row_nnz = 1;
  for (int c = 0; c < k.outerSize(); ++c) row_nnz = std::max<Eigen::Index>(row_nnz, k.col(c).nonZeros());
  const Long u = std::numeric_limits<Long>::epsilon() / 2;
  Eigen::VectorXd ref(s.n_modes());
  error.resize(s.n_modes());
  for (int j = 0; j < s.n_modes(); ++j) {
    LongVector x = s.vectors.col(j).cast<Long>();
    Long rho = (x.dot(k * x)) / x.dot(m * x), previous = rho;
    if (j >= s.n_rigid)
      for (int step = 0; step < 2; ++step) {
        const LongSparse shifted = k - rho * m;
        Eigen::SimplicialLDLT<LongSparse> ldlt(shifted);
        EXPECT_EQ(ldlt.info(), Eigen::Success) << "mode " << j + 1;
        const LongVector y = ldlt.solve(LongVector(m * x));
        x = y / std::sqrt(y.dot(m * y));
        previous = rho;
        rho = x.dot(k * x) / x.dot(m * x);
      }
    const LongVector x_abs = x.cwiseAbs();
    ref(j) = static_cast<double>(rho);
    error(j) = static_cast<double>(std::abs(rho - previous) +
                                   u * std::sqrt(static_cast<Long>(row_nnz)) * x_abs.dot(k_abs * x_abs) / x.dot(m * x));
  }
  return ref;
}

/// All eigenvalues of the kept pencil by a dense solve in long double (for the count of modes
/// below the highest one found; its normwise error, 10 n u_ld λ_max, is too coarse for digits).
Eigen::VectorXd dense_spectrum(const fem::Solution& s) {
  using Long = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const Long k = Eigen::MatrixXd(s.stiffness).cast<long double>(), m = Eigen::MatrixXd(s.mass).cast<long double>();
  Eigen::GeneralizedSelfAdjointEigenSolver<Long> dense(k, m, Eigen::EigenvaluesOnly);
  EXPECT_EQ(dense.info(), Eigen::Success);
  return dense.eigenvalues().cast<double>();
}

/// Checks every mode of `s` against its refined reference (`ref`, `ref_error`): λ within its
/// bound plus the reference's error, the frequency to the claimed digits; and against the dense
/// spectrum `all` that no eigenvalue below the highest mode found is missed (Outcome::missed).
Outcome check_against(const fem::Solution& s, const Eigen::VectorXd& ref, const Eigen::VectorXd& ref_error,
                      const Eigen::VectorXd& all, const std::string& name, bool expect_complete) {
  Outcome o;
  o.claimed = s.min_digits;
  for (int j = 0; j < s.n_modes(); ++j) {
    if (j < s.n_rigid) continue;
    const double d = std::abs(s.eigenvalues(j) - ref(j));
    EXPECT_LE(d, s.eigenvalue_bounds(j) + ref_error(j))
        << name << ": mode " << j + 1 << " lambda " << s.eigenvalues(j) << " reference " << ref(j) << " bound "
        << s.eigenvalue_bounds(j) << " reference error " << ref_error(j);
    if (std::getenv("GEARVIB_DEBUG_BOUNDS"))
      std::printf("  mode %d lambda %.10e ref %.10e d %.2e bound %.2e ref error %.2e ratio %.2f\n", j + 1, s.eigenvalues(j), ref(j),
                  d, s.eigenvalue_bounds(j), ref_error(j), d / s.eigenvalue_bounds(j));
    const double f = s.frequencies_hz(j), f_ref = std::sqrt(std::max(ref(j), 0.0)) / (2.0 * M_PI);
    const double kept = std::min(15.9, -std::log10(std::max(std::abs(f - f_ref) / f_ref, 1e-16)));
    o.kept = std::min(o.kept, kept);
    o.reference = std::min(o.reference, std::clamp(-std::log10(0.5 * ref_error(j) / std::max(ref(j), 1e-300)), 0.0, 19.0));
    // the claim, allowing the reference's own error (halved for a frequency)
    EXPECT_LE(std::abs(f - f_ref), std::pow(10.0, -s.digits(j)) * f + 0.5 * ref_error(j) / std::max(ref(j), 1e-300) * f_ref)
        << name << ": mode " << j + 1 << " at " << f << " Hz claims " << s.digits(j) << " digits, keeps " << kept;
  }
  if (s.n_modes() > 0) {
    const double top = s.eigenvalues(s.n_modes() - 1) + s.eigenvalue_bounds(s.n_modes() - 1);
    const double coarse = 10.0 * static_cast<double>(all.size()) * static_cast<double>(std::numeric_limits<long double>::epsilon()) *
                          all.cwiseAbs().maxCoeff();
    o.missed = static_cast<int>((all.array() <= top + coarse).count()) - s.n_modes();
  }
  if (expect_complete) {
    EXPECT_EQ(o.missed, 0) << name << ": eigenvalues of the pencil below the highest mode found were missed";
  }
  return o;
}

struct Run {
  fem::Solution solution;
  double seconds = 0.0;
};

Run timed_solve(const fem::Problem& problem, const fem::SolveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Run r;
  r.solution = fem::solve(problem, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

fem::Problem scene_problem(const std::string& text, const std::string& name) {
  const lumped::Scene scene = io::parse_scene(text, name + ".toml");
  return fem::make_problem(scene, fem::scene_mesh(scene, name + ".toml"), name + ".toml");
}

/// Solves `problem` and checks it against the dense long double reference, or, above
/// kDenseReference coordinates, against the same solve at the shift `second_shift`.
Outcome run_case(const std::string& name, const fem::Problem& problem, fem::SolveOptions options, bool expect_complete = true) {
  options.keep_matrices = true;
  const Run run = timed_solve(problem, options);
  const fem::Solution& s = run.solution;
  EXPECT_NE(s.status, Status::failed) << name << ": " << s.message;
  if (s.status == Status::failed) return {};
  Outcome o;
  if (s.n_dofs <= kDenseReference) {
    Eigen::VectorXd error;
    const Eigen::VectorXd ref = refined_reference(s, error);
    o = check_against(s, ref, error, dense_spectrum(s), name, expect_complete);
    report(name, s, o, run.seconds, "long double RQI + dense count");
  } else {
    fem::SolveOptions other = options;
    other.keep_matrices = false;
    other.shift = 9.0 * s.shift;
    const fem::Solution t = timed_solve(problem, other).solution;
    EXPECT_NE(t.status, Status::failed) << name << ": " << t.message;
    o.claimed = s.min_digits;
    o.reference = t.min_digits;
    const int n = std::min(s.n_modes(), t.n_modes());
    EXPECT_EQ(s.n_rigid, t.n_rigid) << name;
    for (int j = s.n_rigid; j < n; ++j) {
      const double f = s.frequencies_hz(j), g = t.frequencies_hz(j);
      const double kept = std::min(15.9, -std::log10(std::max(std::abs(f - g) / f, 1e-16)));
      o.kept = std::min(o.kept, kept);
      EXPECT_LE(std::abs(f - g), (std::pow(10.0, -s.digits(j)) + std::pow(10.0, -t.digits(j))) * f)
          << name << ": mode " << j + 1 << " at " << f << " Hz, " << g << " Hz at the second shift";
    }
    report(name, s, o, run.seconds, "second shift");
  }
  if (expect_complete) {
    EXPECT_GE(o.claimed, 6.0) << name << ": " << s.message;
    for (const auto& w : s.warnings)  // the one warning a case may carry is the locking one it is about
      EXPECT_EQ(w.kind, fem::SolverWarning::Kind::volumetric_locking) << name << ": " << fem::to_string(w, s);
  }
  return o;
}

fem::SolveOptions modes(int n) {
  fem::SolveOptions o;
  o.modes = n;
  return o;
}

// ---- stiffness contrast ----

TEST(FeStability, NearRigidAndSoftBodies) {
  PairSpec near_rigid;
  near_rigid.pinion_modulus = near_rigid.gear_modulus = 2.06e14;
  const fem::Problem problem = scene_problem(pair_scene(near_rigid), "near_rigid");
  run_case("near-rigid discs (E x 1e3)", problem, modes(9));
  // past the rigid bodies' 9 flexible modes the next ones are disc modes at ~1 MHz, which a
  // shift set for the band cannot resolve (θ = 1/(λ − σ) at 1e-11 of the largest): the claimed
  // digits say so, by mode
  const fem::Solution past = fem::solve(problem, modes(12));
  EXPECT_EQ(past.status, Status::inaccurate);
  EXPECT_NE(past.message.find("frequency digits: mode "), std::string::npos) << past.message;
  PairSpec soft;
  soft.pinion_modulus = soft.gear_modulus = 2.06e7;
  run_case("soft discs (E / 1e4)", scene_problem(pair_scene(soft), "soft"), modes(14));
  PairSpec contrast;
  contrast.gear_modulus = 2.06e14;
  contrast.pinion_modulus = 2.06e7;
  run_case("soft pinion beside near-rigid gear (1e7 contrast)", scene_problem(pair_scene(contrast), "contrast"), modes(14));
}

TEST(FeStability, MeshSpringsAndBearingsFromFreeToStiff) {
  for (const double k : {1e5, 1e13}) {
    PairSpec p;
    p.mesh_stiffness = k;
    run_case("mesh spring " + io::format("%.0e", k) + " N/m", scene_problem(pair_scene(p), "mesh_spring"), modes(12));
  }
  for (const double k : {0.0, 1e13}) {
    PairSpec p;
    p.bearing = k;
    run_case(k == 0.0 ? std::string("no bearings (free bodies)") : "bearings " + io::format("%.0e", k) + " N/m",
             scene_problem(pair_scene(p), "bearing"), modes(12));
  }
}

TEST(FeStability, EngineAndLoadInertiasFromTinyToHuge) {
  for (const double j : {1e-6, 1e6}) {
    PairSpec p;
    p.engine_inertia = p.load_inertia = j;
    run_case("engine and load inertia " + io::format("%.0e", j) + " kg m^2", scene_problem(pair_scene(p), "inertia"), modes(12));
  }
}

// ---- geometry ----

TEST(FeStability, ThinDiscsOneElementThroughTheThickness) {
  PairSpec p;
  p.face_width = 0.0009;  // face width / pinion diameter = 1/100
  run_case("thin discs (b / d = 1/100, one element through)", scene_problem(pair_scene(p), "thin"), modes(12));
}

TEST(FeStabilityHeavy, ASlenderCounterShaft) {
  run_case("slender counter-shaft (L / d = 50)", scene_problem(slender_shaft_scene(), "slender"), modes(16));
}

TEST(FeStabilityHeavy, StronglyGradedSizes) {
  // a curvature sizing of 64 elements per circle against a 20 mm body size: cells from ~1 mm at
  // the bore to the body size
  PairSpec p;
  p.curvature = 64;
  p.element_size = 0.02;
  run_case("strongly graded sizes (64 per circle, h = 20 mm)", scene_problem(pair_scene(p), "graded"), modes(12));
}

TEST(FeStability, NearlyIncompressibleSolidsSolveAndTheProgramWarnsOfLocking) {
  for (const double nu : {0.49, 0.499}) {
    PairSpec p;
    p.poisson = nu;
    const fem::Problem problem = scene_problem(pair_scene(p), "locking");
    run_case("nu = " + io::format_number(nu) + " (P1)", problem, modes(12));
    const fem::Solution s = fem::solve(problem, modes(12));
    bool warned = false;
    for (const auto& w : s.warnings) warned |= w.kind == fem::SolverWarning::Kind::volumetric_locking && w.value == nu;
    EXPECT_TRUE(warned) << s.message;
  }
}

// ---- spectrum ----

TEST(FeStability, ExactlyRepeatedPairsOfASymmetricFreeBar) {
  const fem::Problem problem = free_problem(symmetric_bar(15, 0.02), 1, 300.0);
  const Outcome o = run_case("free square bar (bending pairs equal to rounding)", problem, modes(10));
  EXPECT_GE(o.kept, 6.0);
  const fem::Solution s = fem::solve(problem, modes(10));
  ASSERT_EQ(s.n_rigid, 6);
  EXPECT_NEAR(s.frequencies_hz(7), s.frequencies_hz(6), 1e-10 * s.frequencies_hz(6)) << "the first bending pair";
}

TEST(FeStability, AClusterThatStraddlesTheRequestedCountIsReturnedWhole) {
  // 6 rigid-body modes, then the first bending pair (modes 7 and 8): one flexible mode asked
  const fem::Problem problem = free_problem(symmetric_bar(15, 0.02), 1, 300.0);
  const fem::Solution s = fem::solve(problem, modes(1));
  ASSERT_NE(s.status, Status::failed) << s.message;
  ASSERT_EQ(s.n_modes(), 8) << "the pair whole";
  run_case("cluster straddling the count (1 asked)", problem, modes(1));
}

TEST(FeStability, ShiftsFarFromAndCloseToAnEigenvalue) {
  const fem::Problem problem = scene_problem(pair_scene(PairSpec{}), "shift");
  fem::SolveOptions far = modes(12), close = modes(12);
  far.shift = -1e12;   // |σ| far above the band (first flexible λ ~ 2e4)
  close.shift = -1e-6;  // next to the rigid-body eigenvalue 0
  // far below the band the shifted eigenvalues agree to 1e-4: Spectra's Lanczos misses modes,
  // the block Lanczos found them all here; either way the program warns, and every mode either
  // reports is an eigenvalue within its bound
  fem::SolveOptions far_spectra = far;
  far_spectra.eigensolver = fem::SolveOptions::Eigensolver::lanczos;
  const Outcome o = run_case("shift -1e12 rad^2/s^2 (far), Spectra Lanczos", problem, far_spectra, /*expect_complete=*/false);
  EXPECT_GT(o.missed, 0);
  run_case("shift -1e12 rad^2/s^2 (far), block Lanczos", problem, far, /*expect_complete=*/false);
  for (const fem::SolveOptions& options : {far, far_spectra}) {
    const fem::Solution s_far = fem::solve(problem, options);
    EXPECT_EQ(s_far.status, Status::inaccurate);
    EXPECT_NE(s_far.message.find("lies more than 10 times below the highest mode found"), std::string::npos) << s_far.message;
  }
  // so close to the rigid-body eigenvalue 0 that K - σM is singular to working precision: a
  // failed status whose message says so and gives the default shift
  const fem::Solution s = fem::solve(problem, close);
  EXPECT_EQ(s.status, Status::failed);
  EXPECT_NE(s.message.find("singular to working precision; the default shift here is"), std::string::npos) << s.message;
  close.shift = -1e-2;
  run_case("shift -1e-2 rad^2/s^2 (near the rigid mode)", problem, close);
}

TEST(FeStability, MoreModesAskedThanExist) {
  PairSpec coarse;
  coarse.element_size = 0.03;
  coarse.curvature = 8;
  const fem::Problem small = scene_problem(pair_scene(coarse), "small");
  const fem::Solution s = fem::solve(small, modes(100000));
  ASSERT_NE(s.status, Status::failed) << s.message;
  EXPECT_EQ(s.n_modes(), s.n_dofs) << "every mode of the " << s.n_dofs << " coordinates";
  run_case("more modes asked than exist (100000)", small, modes(100000));
}

TEST(FeStabilityHeavy, FifteenHundredModes) {
  // 1500 of 1787 modes: half the problem or more goes to the dense solve (kDenseAllModesLimit)
  PairSpec p;
  p.element_size = 0.01;
  run_case("1500 modes of 1787 coordinates", scene_problem(pair_scene(p), "many"), modes(1500));
}

}  // namespace
}  // namespace gearvib::test
