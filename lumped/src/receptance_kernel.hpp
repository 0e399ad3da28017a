#pragma once
// The inner kernel of the modal frequency response (private header): for a block of frequency
// points, the receptances of every mode and their sums over the modes, Y = A H. It runs the
// whole time of a sweep's response and of a layout map, so it is compiled for several
// instruction sets in one binary and the widest one the CPU has is chosen at run time
// (docs/benchmarks.md, "Runtime dispatch").

namespace gearvib::lumped {

/// Frequency points per block.
inline constexpr int kReceptanceBlock = 16;

/// The instruction sets the kernel is compiled for, narrowest first.
enum class KernelPath : int { baseline = 0, avx2_fma = 1, avx512 = 2 };

/// "x86-64", "avx2+fma", "avx512".
const char* to_string(KernelPath path);
/// Whether this CPU runs `path`.
bool cpu_runs(KernelPath path);
/// The path the response uses: the widest the CPU runs (the environment variable
/// GEARVIB_KERNEL = x86-64, avx2+fma or avx512 narrows it, for comparisons; a path the CPU
/// cannot run, or an unknown name, falls back to the widest it can).
KernelPath kernel_path();

/// For each mode r < n_modes (ω_r = wr[r], damping ratio zeta) and each point q of the block
/// (ω = w[q]): H_r(ω) = 1 / (ω_r² − ω² + 2iζω_rω), and for each row k < rows
/// y_re[k·B + q] += a[k + rows·r] · Re H_r, y_im likewise (B = kReceptanceBlock; `a` column-major).
/// y_re and y_im are added to, not cleared.
void accumulate_receptances(KernelPath path, const double* a, int rows, const double* wr, int n_modes, double zeta,
                            const double* w, double* y_re, double* y_im);

}  // namespace gearvib::lumped
