#pragma once
// The inner kernel of the modal frequency response (private header): the receptances of every
// mode at every frequency point and their sums over the modes, Y = G diag(f) H. It runs the
// whole time of a sweep's response and of a layout map, so it is compiled for several
// instruction sets in one binary and the widest one the CPU has is chosen at run time
// (docs/benchmarks.md, "Runtime dispatch").

namespace gearvib::lumped {

/// The kernel takes the frequency points in whole blocks of this many (pad the rest).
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

/// For each mode r < n_modes (ω_r = wr[r], damping ratio zeta) and each point p < n_points
/// (ω = w[p], n_points a multiple of kReceptanceBlock): H_r(ω) = 1 / (ω_r² − ω² + 2iζω_rω). For
/// each group h < n_groups of complex modal forces f_h,r = f_re[h + n_groups·r] + i f_im[…] and
/// each output o < n_out with the real projections g_o,r = g[o + n_out·r]:
/// y_h,o(ω_p) = Σ_r g_o,r f_h,r H_r(ω_p), into row h·n_out + o of y_re and y_im (rows of
/// n_points; written, not added to). The sums stay in registers for a few outputs and points
/// at a time.
void sum_receptances(KernelPath path, const double* g, int n_out, const double* f_re, const double* f_im, int n_groups,
                     const double* wr, int n_modes, double zeta, const double* w, int n_points, double* y_re,
                     double* y_im);

}  // namespace gearvib::lumped
