// The stability suite as a table: for each extreme scene, the spread of the spectrum, the
// arithmetic used, the digits claimed and the digits kept against a 256-bit reference.
// Run: build/bench/stability_report > docs/stability-table.md
#include <cmath>
#include <cstdio>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "stability_cases.hpp"

int main() {
  using namespace gearvib;
  std::printf("| case | dofs | rigid | omega^2 range | precision | digits claimed | digits kept (reference) | status |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& c : test::stability_cases()) {
    const lumped::System system = lumped::assemble(lumped::make_gear_train(c.scene));
    const lumped::ModalResult r = lumped::solve_modes(system);
    std::string kept = "(no reference: too large)";
    if (c.reference) {
      const Eigen::VectorXd ref = test::reference_eigenvalues(system);
      double worst = 0.0;
      for (int k = r.n_rigid; k < r.n_modes(); ++k) {
        const double f = std::sqrt(ref(k)) / (2.0 * M_PI);
        worst = std::max(worst, std::abs(r.frequencies_hz(k) - f) / f);
      }
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.1f", worst > 0.0 ? std::min(-std::log10(worst), 16.0) : 16.0);
      kept = buffer;
    }
    std::string status = gearvib::to_string(r.status);
    if (!r.message.empty()) status += ": " + r.message;
    std::printf("| %s | %d | %d | %.1e | %s | %.1f | %s | %s |\n", c.name.c_str(), r.n_modes(), r.n_rigid,
                r.condition, r.precision.c_str(), r.min_digits, kept.c_str(), status.c_str());
  }
  return 0;
}
