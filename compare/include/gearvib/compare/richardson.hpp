#pragma once
/// \file
/// Richardson extrapolation of a discretised quantity to its limit h → 0.

namespace gearvib::compare {

/// The limit of f(h) = f∞ + C h^p from three sizes h[0] > h[1] > h[2], with the observed
/// order p solved from the three values; when they are not monotone or p leaves [0.5, 8],
/// p = `assumed_order` on the two finest (`observed` false).
struct Extrapolation {
  double limit = 0.0, order = 0.0;
  bool observed = false;
  /// An uncertainty of `limit`, same unit: |limit − the two finest sizes' limit at
  /// `assumed_order`|, the spread between the two extrapolations (when the order is assumed it
  /// is |limit − f[2]|, the extrapolation step itself). NaN, not available, where a study takes
  /// one run's value as the limit.
  double uncertainty = 0.0;
};
Extrapolation richardson(const double h[3], const double f[3], double assumed_order);

}  // namespace gearvib::compare
