// The receptance kernel for each instruction set (receptance_kernel.hpp). One body, written in
// GCC's vector types and inlined into one function per target, at the width of that target's
// registers.
#include "receptance_kernel.hpp"

#include <cstdlib>
#include <cstring>
#include <initializer_list>

// The vector types never cross a call (every function that takes or returns one is inlined
// into the function of its own target), so GCC's note that their calling convention depends on
// the target does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace gearvib::lumped {

namespace {

constexpr int B = kReceptanceBlock;

// A few doubles as one value (GCC's vector extension): each path takes the width of its
// registers (2 for SSE2, 4 for AVX2, 8 for AVX-512), so the one body below is the kernel of
// every path and its operations map one to one onto the target's instructions.
typedef double V2 __attribute__((vector_size(16)));
typedef double V4 __attribute__((vector_size(32)));
typedef double V8 __attribute__((vector_size(64)));

template <typename V>
__attribute__((always_inline)) inline V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <typename V>
__attribute__((always_inline)) inline void store(double* p, V v) {
  std::memcpy(p, &v, sizeof v);
}

// Group h's outputs o0 … o0+R−1 over all points, P = 2L points at a time: the 4R partial sums
// (real and imaginary, two vectors of points) stay in registers across the modes, so that each
// mode costs its term f_h,r H_r once and 4R fused multiply-adds, and nothing is loaded but the
// coefficients.
template <typename V, int R>
__attribute__((always_inline)) inline void outputs_tile(const double* g, int n_out, int o0, const double* f_re,
                                                        const double* f_im, int n_groups, int h, const double* wr,
                                                        int n_modes, double zeta, const double* w, int n_points,
                                                        double* y_re, double* y_im) {
  constexpr int L = static_cast<int>(sizeof(V) / sizeof(double)), T = 2, P = L * T;
  static_assert(B % P == 0, "a block is a whole number of tiles");
  for (int p0 = 0; p0 < n_points; p0 += P) {
    V omega[T], omega2[T];
    for (int v = 0; v < T; ++v) omega[v] = load<V>(w + p0 + L * v), omega2[v] = omega[v] * omega[v];
    V sum_re[R][T], sum_im[R][T];
    for (int k = 0; k < R; ++k)
      for (int v = 0; v < T; ++v) sum_re[k][v] = V{}, sum_im[k][v] = V{};
    for (int r = 0; r < n_modes; ++r) {
      const double wr2 = wr[r] * wr[r], c = 2.0 * zeta * wr[r];
      const double fr = f_re[h + static_cast<long>(n_groups) * r], fi = f_im[h + static_cast<long>(n_groups) * r];
      // f H = f (a − ib) / (a² + b²), a = ω_r² − ω², b = 2ζω_rω
      V tr[T], ti[T];
      for (int v = 0; v < T; ++v) {
        const V a = wr2 - omega2[v], b = c * omega[v];
        const V inv = 1.0 / (a * a + b * b);
        tr[v] = (fr * a + fi * b) * inv;
        ti[v] = (fi * a - fr * b) * inv;
      }
      const double* gr = g + static_cast<long>(n_out) * r + o0;
      for (int k = 0; k < R; ++k) {
        const double gk = gr[k];
        for (int v = 0; v < T; ++v) {
          sum_re[k][v] += gk * tr[v];
          sum_im[k][v] += gk * ti[v];
        }
      }
    }
    for (int k = 0; k < R; ++k) {
      const long row = static_cast<long>(h) * n_out + o0 + k;
      for (int v = 0; v < T; ++v) {
        store<V>(y_re + row * n_points + p0 + L * v, sum_re[k][v]);
        store<V>(y_im + row * n_points + p0 + L * v, sum_im[k][v]);
      }
    }
  }
}

template <typename V>
__attribute__((always_inline)) inline void body(const double* g, int n_out, const double* f_re, const double* f_im,
                                                int n_groups, const double* wr, int n_modes, double zeta, const double* w,
                                                int n_points, double* y_re, double* y_im) {
  for (int h = 0; h < n_groups; ++h) {
    int o0 = 0;
    for (; o0 + 3 <= n_out; o0 += 3)
      outputs_tile<V, 3>(g, n_out, o0, f_re, f_im, n_groups, h, wr, n_modes, zeta, w, n_points, y_re, y_im);
    if (n_out - o0 == 2)
      outputs_tile<V, 2>(g, n_out, o0, f_re, f_im, n_groups, h, wr, n_modes, zeta, w, n_points, y_re, y_im);
    if (n_out - o0 == 1)
      outputs_tile<V, 1>(g, n_out, o0, f_re, f_im, n_groups, h, wr, n_modes, zeta, w, n_points, y_re, y_im);
  }
}

#define GEARVIB_KERNEL_ARGS                                                                                    \
  const double *g, int n_out, const double *f_re, const double *f_im, int n_groups, const double *wr, int n_modes, \
      double zeta, const double *w, int n_points, double *y_re, double *y_im
#define GEARVIB_KERNEL_CALL g, n_out, f_re, f_im, n_groups, wr, n_modes, zeta, w, n_points, y_re, y_im

#if defined(__x86_64__) && defined(__GNUC__)
#define GEARVIB_KERNEL_DISPATCH 1
__attribute__((target("avx2,fma"))) void body_avx2(GEARVIB_KERNEL_ARGS) { body<V4>(GEARVIB_KERNEL_CALL); }
__attribute__((target("avx512f,avx512dq,avx512vl,avx2,fma"))) void body_avx512(GEARVIB_KERNEL_ARGS) {
  body<V8>(GEARVIB_KERNEL_CALL);
}
#endif

void body_baseline(GEARVIB_KERNEL_ARGS) { body<V2>(GEARVIB_KERNEL_CALL); }

KernelPath widest() {
  if (cpu_runs(KernelPath::avx512)) return KernelPath::avx512;
  if (cpu_runs(KernelPath::avx2_fma)) return KernelPath::avx2_fma;
  return KernelPath::baseline;
}

}  // namespace

const char* to_string(KernelPath path) {
  switch (path) {
    case KernelPath::avx2_fma: return "avx2+fma";
    case KernelPath::avx512: return "avx512";
    case KernelPath::baseline: break;
  }
  return "x86-64";
}

bool cpu_runs(KernelPath path) {
#ifdef GEARVIB_KERNEL_DISPATCH
  // read once: sum_receptances() asks on every call
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  static const bool avx512 =
      avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
  constexpr bool avx2 = false, avx512 = false;
#endif
  switch (path) {
    case KernelPath::baseline: return true;
    case KernelPath::avx2_fma: return avx2;
    case KernelPath::avx512: return avx512;
  }
  return false;
}

KernelPath kernel_path() {
  static const KernelPath chosen = [] {
    const KernelPath best = widest();
    const char* asked = std::getenv("GEARVIB_KERNEL");
    if (!asked) return best;
    for (KernelPath p : {KernelPath::baseline, KernelPath::avx2_fma, KernelPath::avx512})
      if (std::strcmp(asked, to_string(p)) == 0 && cpu_runs(p)) return p;
    return best;
  }();
  return chosen;
}

void sum_receptances(KernelPath path, GEARVIB_KERNEL_ARGS) {
#ifdef GEARVIB_KERNEL_DISPATCH
  if (path == KernelPath::avx512 && cpu_runs(path)) return body_avx512(GEARVIB_KERNEL_CALL);
  if (path == KernelPath::avx2_fma && cpu_runs(path)) return body_avx2(GEARVIB_KERNEL_CALL);
#endif
  (void)path;
  body_baseline(GEARVIB_KERNEL_CALL);
}

}  // namespace gearvib::lumped
