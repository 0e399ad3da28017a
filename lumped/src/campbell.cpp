#include "gearvib/lumped/campbell.hpp"

#include <algorithm>
#include <set>
#include <string>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/lumped/response.hpp"

namespace gearvib::lumped {

Campbell campbell(const Scene& scene, const ModalResult& modes, const std::vector<ModeClass>& classes, double from_rpm,
                  double to_rpm, const std::vector<int>& harmonics) {
  io::require(from_rpm >= 0.0 && to_rpm > from_rpm, "CampbellOptions", "to_rpm", io::format_number(to_rpm),
              "need 0 <= from < to (rpm); from is " + io::format_number(from_rpm));
  io::require(!harmonics.empty(), "CampbellOptions", "harmonics", "none", "give at least one harmonic");
  for (int k : harmonics)
    io::require(k >= 1 && k <= 100, "CampbellOptions", "harmonics", std::to_string(k), "each harmonic must lie in 1..100");
  Campbell c;
  c.from_rpm = from_rpm;
  c.to_rpm = to_rpm;
  const std::set<int> distinct(harmonics.begin(), harmonics.end());
  c.harmonics.assign(distinct.begin(), distinct.end());
  const double first = scene.meshes.front().pinion.teeth / 60.0;  // f_m,1 per rpm
  for (double ratio : mesh_frequency_ratios(scene)) c.mesh_hz_per_rpm.push_back(first * ratio);
  const double top_rate = *std::max_element(c.mesh_hz_per_rpm.begin(), c.mesh_hz_per_rpm.end()) * c.harmonics.back();
  const double reach = 1.1 * top_rate * to_rpm;  // no harmonic reaches a mode above this
  for (int r = modes.n_rigid; r < modes.n_modes(); ++r) {
    const double f = modes.frequencies_hz(r);
    if (f > reach) break;
    c.modes.push_back(r);
    c.frequencies_hz.push_back(f);
    for (std::size_t j = 0; j < c.mesh_hz_per_rpm.size(); ++j)
      for (int k : c.harmonics) {
        const double rpm = f / (k * c.mesh_hz_per_rpm[j]);
        if (rpm < from_rpm || rpm > to_rpm) continue;
        const auto& shares = classes[static_cast<std::size_t>(r)].mesh_energy_share;
        c.crossings.push_back({rpm, r, f, static_cast<int>(j), k, j < shares.size() ? shares[j] : 0.0});
      }
  }
  // the diagram's top: the modes with some room, or the harmonics' reach when they stay below
  c.max_hz = c.frequencies_hz.empty() ? reach : std::min(reach, 1.15 * c.frequencies_hz.back());
  std::sort(c.crossings.begin(), c.crossings.end(), [](const CampbellCrossing& a, const CampbellCrossing& b) {
    return a.rpm != b.rpm ? a.rpm < b.rpm : a.mode < b.mode;
  });
  return c;
}

}  // namespace gearvib::lumped
