// Numerical stability on stiff and extreme scenes: every solve meets its invariants, counts the
// rigid-body modes of the known null space, and each frequency it reports is as accurate as the
// digits it claims, against a 256-bit reference solve of the same K and M.
#include <cmath>

#include <gtest/gtest.h>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "stability_cases.hpp"

namespace gearvib::test {
namespace {

class Stability : public ::testing::TestWithParam<StabilityCase> {};

TEST_P(Stability, ClaimsOnlyTheDigitsItKeeps) {
  const StabilityCase& c = GetParam();
  const lumped::System system = lumped::assemble(lumped::make_gear_train(c.scene));
  const lumped::ModalResult r = lumped::solve_modes(system);
  ASSERT_NE(r.status, gearvib::Status::failed) << r.message;
  EXPECT_LT(r.max_residual, 1e-12);
  EXPECT_LT(r.orthogonality_error, 1e-9);
  if (c.expected_rigid >= 0) {
    EXPECT_EQ(r.n_rigid, c.expected_rigid);
  }
  if (r.status == gearvib::Status::success) {
    EXPECT_GE(r.min_digits, 6.0);
  } else {
    EXPECT_FALSE(r.message.empty());
  }
  if (!c.reference) return;
  const Eigen::VectorXd ref = reference_eigenvalues(system);
  const double top = ref.cwiseAbs().maxCoeff();
  // K holds its data rounded to double, so its exact null space is blurred to eigenvalues of
  // about ε‖K‖: the reference's rigid-body modes are the ones at that level, the first
  // flexible one lies above it (unless the solve already said it cannot resolve it).
  const double rounding = 100.0 * r.n_modes() * 2.2e-16 * top;
  for (int k = 0; k < r.n_rigid; ++k)
    EXPECT_LE(std::abs(ref(k)), rounding) << "mode " << k + 1 << " is rigid for the solver only";
  if (r.status == gearvib::Status::success && r.n_rigid < r.n_modes()) {
    EXPECT_GT(ref(r.n_rigid), rounding) << "the first flexible mode is rigid for the reference";
  }
  for (int k = r.n_rigid; k < r.n_modes(); ++k) {
    const double f_ref = std::sqrt(ref(k)) / (2.0 * M_PI);
    const double error = std::abs(r.frequencies_hz(k) - f_ref) / f_ref;
    // The claimed digits are an upper bound on the error (kept conservative by a factor 10).
    EXPECT_LE(error, 10.0 * std::pow(10.0, -r.digits(k)))
        << "mode " << k + 1 << ": f = " << r.frequencies_hz(k) << " Hz, reference " << f_ref
        << ", claimed " << r.digits(k) << " digits";
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Stability, ::testing::ValuesIn(stability_cases()),
                         [](const auto& info) {
                           std::string name = std::to_string(info.index) + "_";
                           for (char ch : info.param.name) name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return name;
                         });

TEST(StabilityNearMechanism, RefusesToClaimWhatItCannotResolve) {
  // Load coupling 1e-12 of the mesh: ω² of that mode is ~1e-15 of ω²_max. Double cannot tell
  // it from zero; long double resolves it to a couple of digits only, and says so.
  for (const auto& c : stability_cases()) {
    if (c.name.find("near-mechanism: load coupling 1e-12") == std::string::npos) continue;
    const lumped::ModalResult r = lumped::solve_modes(lumped::assemble(lumped::make_gear_train(c.scene)));
    EXPECT_EQ(r.precision, "long double");
    EXPECT_EQ(r.status, gearvib::Status::inaccurate);
    EXPECT_NE(r.message.find("significant digits"), std::string::npos) << r.message;
    EXPECT_EQ(r.n_rigid, 5);  // the structure of K still counts the coupled load as flexible
    return;
  }
  FAIL() << "case missing";
}

TEST(StabilityNearMechanism, ExtendedPrecisionRescuesAMilderOne) {
  for (const auto& c : stability_cases()) {
    if (c.name.find("near-mechanism: load coupling 1e-09") == std::string::npos) continue;
    lumped::ModalOptions double_only;
    double_only.extended_precision = false;
    const lumped::System system = lumped::assemble(lumped::make_gear_train(c.scene));
    const lumped::ModalResult d = lumped::solve_modes(system, double_only);
    const lumped::ModalResult l = lumped::solve_modes(system);
    EXPECT_LT(d.min_digits, 6.0);
    EXPECT_EQ(d.status, gearvib::Status::inaccurate);
    EXPECT_EQ(l.precision, "long double");
    EXPECT_EQ(l.status, gearvib::Status::success) << l.message;
    return;
  }
  FAIL() << "case missing";
}

}  // namespace
}  // namespace gearvib::test
