// The response kernel on every instruction set this CPU runs: each path against a plain
// complex-arithmetic sum, and against the others, to 1e-12 relative.
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "receptance_kernel.hpp"

namespace gearvib::lumped {
namespace {

TEST(ReceptanceKernel, EveryPathThisCpuRunsGivesTheComplexSumTo1e12) {
  constexpr int B = kReceptanceBlock;
  const int n_modes = 23, n_points = 2 * B;
  const double zeta = 0.02;
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> wr(n_modes), w(n_points);
  for (int r = 0; r < n_modes; ++r) wr[r] = 2.0 * M_PI * (300.0 + 150.0 * r);
  for (int p = 0; p < n_points; ++p) w[p] = 2.0 * M_PI * (1000.0 + 2.0 * p);  // across modes 5 and 6
  // 1 to 7 outputs (every tiling of the outputs in threes, with one or two left over), one or
  // two groups of modal forces
  for (int groups = 1; groups <= 2; ++groups)
    for (int n_out = 1; n_out <= 7; ++n_out) {
      std::vector<double> g(static_cast<std::size_t>(n_out * n_modes)), f_re(static_cast<std::size_t>(groups * n_modes)),
          f_im(f_re.size());
      for (double& x : g) x = unit(random);
      for (double& x : f_re) x = unit(random);
      for (double& x : f_im) x = unit(random);
      // the reference: y_h,o = Σ_r g_o,r f_h,r / (ω_r² − ω² + 2iζω_rω), in std::complex
      const int rows = groups * n_out;
      std::vector<std::complex<double>> expected(static_cast<std::size_t>(rows * n_points));
      for (int h = 0; h < groups; ++h)
        for (int o = 0; o < n_out; ++o)
          for (int p = 0; p < n_points; ++p)
            for (int r = 0; r < n_modes; ++r) {
              const auto f = static_cast<std::size_t>(h + groups * r);
              expected[static_cast<std::size_t>((h * n_out + o) * n_points + p)] +=
                  g[static_cast<std::size_t>(o + n_out * r)] * std::complex<double>(f_re[f], f_im[f]) /
                  std::complex<double>(wr[r] * wr[r] - w[p] * w[p], 2.0 * zeta * wr[r] * w[p]);
            }
      int ran = 0;
      for (KernelPath path : {KernelPath::baseline, KernelPath::avx2_fma, KernelPath::avx512}) {
        if (!cpu_runs(path)) continue;
        ++ran;
        // written, not added to: start from garbage
        std::vector<double> y_re(expected.size(), 7.0), y_im(expected.size(), -7.0);
        sum_receptances(path, g.data(), n_out, f_re.data(), f_im.data(), groups, wr.data(), n_modes, zeta, w.data(),
                        n_points, y_re.data(), y_im.data());
        double worst = 0.0;
        for (std::size_t i = 0; i < expected.size(); ++i)
          worst = std::max(worst, std::abs(std::complex<double>(y_re[i], y_im[i]) - expected[i]) / std::abs(expected[i]));
        EXPECT_LT(worst, 1e-12) << to_string(path) << ", " << groups << " groups of " << n_out << " outputs";
      }
      EXPECT_GE(ran, 1);
    }
  EXPECT_TRUE(cpu_runs(KernelPath::baseline));
  EXPECT_TRUE(cpu_runs(kernel_path())) << "the chosen path must be one this CPU runs";
}

}  // namespace
}  // namespace gearvib::lumped
