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
  const int rows = 7, n_modes = 23;
  const double zeta = 0.02;
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> a(static_cast<std::size_t>(rows * n_modes)), wr(n_modes), w(B);
  for (double& x : a) x = unit(random);
  for (int r = 0; r < n_modes; ++r) wr[r] = 2.0 * M_PI * (300.0 + 150.0 * r);
  for (int q = 0; q < B; ++q) w[q] = 2.0 * M_PI * (1000.0 + 2.0 * q);  // across modes 5 and 6
  // the reference: y_k = Σ_r a_kr / (ω_r² − ω² + 2iζω_rω), in std::complex
  std::vector<std::complex<double>> expected(static_cast<std::size_t>(rows * B));
  for (int k = 0; k < rows; ++k)
    for (int q = 0; q < B; ++q)
      for (int r = 0; r < n_modes; ++r)
        expected[static_cast<std::size_t>(k * B + q)] +=
            a[static_cast<std::size_t>(k + rows * r)] / std::complex<double>(wr[r] * wr[r] - w[q] * w[q], 2.0 * zeta * wr[r] * w[q]);
  int ran = 0;
  for (KernelPath path : {KernelPath::baseline, KernelPath::avx2_fma, KernelPath::avx512}) {
    if (!cpu_runs(path)) continue;
    ++ran;
    // added to, not cleared: start from offsets of the size of the sums (about 1e-8), so that
    // taking them away again loses no digits
    const double re0 = 3e-8, im0 = -2e-8;
    std::vector<double> y_re(static_cast<std::size_t>(rows * B), re0), y_im(y_re.size(), im0);
    accumulate_receptances(path, a.data(), rows, wr.data(), n_modes, zeta, w.data(), y_re.data(), y_im.data());
    double worst = 0.0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const std::complex<double> got(y_re[i] - re0, y_im[i] - im0);
      worst = std::max(worst, std::abs(got - expected[i]) / std::abs(expected[i]));
    }
    EXPECT_LT(worst, 1e-12) << to_string(path);
  }
  EXPECT_GE(ran, 1);
  EXPECT_TRUE(cpu_runs(KernelPath::baseline));
  EXPECT_TRUE(cpu_runs(kernel_path())) << "the chosen path must be one this CPU runs";
}

}  // namespace
}  // namespace gearvib::lumped
