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

template <typename V>
__attribute__((always_inline)) inline void body(const double* a, int rows, const double* wr, int n_modes, double zeta,
                                                const double* w, double* y_re, double* y_im) {
  constexpr int L = static_cast<int>(sizeof(V) / sizeof(double)), N = B / L;
  static_assert(B % L == 0, "the block is a whole number of vectors");
  V omega[N], omega2[N];
  for (int v = 0; v < N; ++v) omega[v] = load<V>(w + L * v), omega2[v] = omega[v] * omega[v];
  for (int r = 0; r < n_modes; ++r) {
    const double wr2 = wr[r] * wr[r], c = 2.0 * zeta * wr[r];
    V hr[N], hi[N];
    for (int v = 0; v < N; ++v) {
      const V re = wr2 - omega2[v], im = c * omega[v];
      const V inv = 1.0 / (re * re + im * im);
      hr[v] = re * inv;
      hi[v] = -im * inv;
    }
    const double* column = a + static_cast<long>(rows) * r;
    for (int k = 0; k < rows; ++k) {
      const double ak = column[k];
      double* yr = y_re + static_cast<long>(k) * B;
      double* yi = y_im + static_cast<long>(k) * B;
      for (int v = 0; v < N; ++v) {
        store<V>(yr + L * v, load<V>(yr + L * v) + ak * hr[v]);
        store<V>(yi + L * v, load<V>(yi + L * v) + ak * hi[v]);
      }
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define GEARVIB_KERNEL_DISPATCH 1
__attribute__((target("avx2,fma"))) void body_avx2(const double* a, int rows, const double* wr, int n_modes, double zeta,
                                                   const double* w, double* y_re, double* y_im) {
  body<V4>(a, rows, wr, n_modes, zeta, w, y_re, y_im);
}
__attribute__((target("avx512f,avx512dq,avx512vl,avx2,fma"))) void body_avx512(const double* a, int rows, const double* wr,
                                                                              int n_modes, double zeta, const double* w,
                                                                              double* y_re, double* y_im) {
  body<V8>(a, rows, wr, n_modes, zeta, w, y_re, y_im);
}
#endif

void body_baseline(const double* a, int rows, const double* wr, int n_modes, double zeta, const double* w, double* y_re,
                   double* y_im) {
  body<V2>(a, rows, wr, n_modes, zeta, w, y_re, y_im);
}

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
  // read once: accumulate_receptances() asks on every block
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

void accumulate_receptances(KernelPath path, const double* a, int rows, const double* wr, int n_modes, double zeta,
                            const double* w, double* y_re, double* y_im) {
#ifdef GEARVIB_KERNEL_DISPATCH
  if (path == KernelPath::avx512 && cpu_runs(path)) return body_avx512(a, rows, wr, n_modes, zeta, w, y_re, y_im);
  if (path == KernelPath::avx2_fma && cpu_runs(path)) return body_avx2(a, rows, wr, n_modes, zeta, w, y_re, y_im);
#endif
  (void)path;
  body_baseline(a, rows, wr, n_modes, zeta, w, y_re, y_im);
}

}  // namespace gearvib::lumped
