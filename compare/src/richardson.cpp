#include "gearvib/compare/richardson.hpp"

#include <cmath>

namespace gearvib::compare {

Extrapolation richardson(const double h[3], const double f[3], double assumed_order) {
  Extrapolation e;
  const double d12 = f[0] - f[1], d23 = f[1] - f[2];
  if (d12 != 0.0 && d23 != 0.0 && (d12 > 0) == (d23 > 0)) {
    // (h1^p − h2^p) / (h2^p − h3^p) = d12 / d23, solved for p by bisection.
    const double target = d12 / d23;
    const auto g = [&](double p) {
      return (std::pow(h[0], p) - std::pow(h[1], p)) / (std::pow(h[1], p) - std::pow(h[2], p)) - target;
    };
    double lo = 0.5, hi = 8.0;
    if (g(lo) * g(hi) < 0.0) {
      for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (g(lo) * g(mid) <= 0.0 ? hi : lo) = mid;
      }
      e.order = 0.5 * (lo + hi);
      e.observed = true;
    }
  }
  if (!e.observed) e.order = assumed_order;
  const auto limit_at = [&](double p) {
    const double hp2 = std::pow(h[1], p), hp3 = std::pow(h[2], p);
    return f[2] + (f[2] - f[1]) * hp3 / (hp2 - hp3);
  };
  e.limit = limit_at(e.order);
  e.uncertainty = e.observed ? std::abs(e.limit - limit_at(assumed_order)) : std::abs(e.limit - f[2]);
  return e;
}

}  // namespace gearvib::compare
