#include "gearvib/fem/layout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/text.hpp"

namespace gearvib::fem {

std::string body_group_name(int b) {
  return std::string(b % 2 == 0 ? "pinion_" : "gear_") + std::to_string(b / 2 + 1);
}

std::string shaft_group_name(int i) { return "countershaft_" + std::to_string(i + 1); }

std::string group_label(const std::string& group) {
  for (const char* kind : {"pinion_", "gear_", "countershaft_"}) {
    const std::string prefix = kind;
    if (group.size() > prefix.size() && group.compare(0, prefix.size(), prefix) == 0 &&
        group.find_first_not_of("0123456789", prefix.size()) == std::string::npos)
      return prefix.substr(0, prefix.size() - 1) + group.substr(prefix.size());
  }
  return group;
}

double Layout::default_element_size() const {
  double thinnest = std::numeric_limits<double>::infinity();
  for (const Cylinder& c : bodies)
    thinnest = std::min({thinnest, c.length, c.outer_radius - c.inner_radius});
  for (const Cylinder& s : shafts) thinnest = std::min(thinnest, 2.0 * (s.outer_radius - s.inner_radius));
  return 0.5 * thinnest;
}

double Layout::volume() const {
  const auto v = [](const Cylinder& c) {
    return M_PI * (c.outer_radius * c.outer_radius - c.inner_radius * c.inner_radius) * c.length;
  };
  double total = 0.0;
  for (const Cylinder& c : bodies) total += v(c);
  for (const Cylinder& s : shafts) total += v(s);
  return total;
}

Layout make_layout(const lumped::Scene& scene, const std::string& source) {
  const auto fail = [&](const std::string& sentence) {
    throw io::InputError(source + ": " + sentence);
  };
  const lumped::GearTrain train = lumped::make_gear_train(scene, lumped::EffectiveStiffness::ignored);
  Layout layout;
  const int n = scene.n_meshes();
  for (int b = 0; b < 2 * n; ++b) {
    const lumped::GearPair& mesh = scene.meshes[b / 2];
    const lumped::GearBody& g = b % 2 == 0 ? mesh.pinion : mesh.gear;
    const std::string key = "mesh[" + std::to_string(b / 2 + 1) + "]." + (b % 2 == 0 ? "pinion" : "gear");
    if (g.mass || g.inertia)
      fail(key + "." + (g.mass ? "mass" : "inertia") +
           ": the FE model takes a body's mass and inertia from its solid; remove the key or "
           "give the body's shape (outer_radius, bore_radius, material.density)");
    const lumped::Body& body = train.bodies[b];
    Cylinder c;
    c.group = body_group_name(b);
    c.start = body.centre - Eigen::Vector3d(0.5 * body.face_width, 0.0, 0.0);
    c.length = body.face_width;
    c.outer_radius = body.outer_radius;
    c.inner_radius = body.inner_radius;
    c.material = g.material.value_or(scene.material);
    // A body on a counter-shaft is fused to it at its bore: the bore must be the shaft's radius.
    const int shaft = b % 2 == 1 ? b / 2 : b / 2 - 1;  // gear i sits on shaft i, pinion i+1 on shaft i
    if (shaft >= 0 && shaft < n - 1) {
      const double r = lumped::radius(scene.countershafts[shaft]);
      if (std::abs(c.inner_radius - r) > 1e-12 * r)
        fail(key + ".bore_radius = " + io::format_number(c.inner_radius) +
             ": the generated FE geometry fuses this body to countershaft[" + std::to_string(shaft + 1) +
             "], so its bore must equal the shaft radius " + io::format_number(r) +
             " (or give [fem] mesh_file)");
    }
    if (scene.fem.coupling_surface == lumped::CouplingSurface::split && !(c.inner_radius > 0.0)) {
      c.hub_radius = scene.fem.hub_radius.value_or(0.25 * c.outer_radius);
      if (!(c.hub_radius < c.outer_radius))
        throw io::InputError(source + ": fem.hub_radius = " + io::format_number(c.hub_radius) + " m: the hub zone of " + key +
                                 " must be smaller than its disc (outer radius " + io::format_number(c.outer_radius) + " m)",
                             "fem.hub_radius");
    }
    layout.bodies.push_back(c);
    layout.centres.push_back(body.centre);
  }
  for (int i = 0; i + 1 < n; ++i) {
    const lumped::Countershaft& s = scene.countershafts[i];
    const lumped::Body& gear = train.bodies[2 * i + 1];
    const lumped::Body& pinion = train.bodies[2 * i + 2];
    if (s.length < 0.5 * (gear.face_width + pinion.face_width))
      fail("countershaft[" + std::to_string(i + 1) + "].length = " + io::format_number(s.length) +
           ": gear " + std::to_string(i + 1) + " and pinion " + std::to_string(i + 2) +
           " overlap in the FE geometry (their half face widths add up to " +
           io::format_number(0.5 * (gear.face_width + pinion.face_width)) + " m)");
    Cylinder c;
    c.group = shaft_group_name(i);
    if (scene.fem.shaft_ends == lumped::ShaftEnds::through) {
      c.start = gear.centre - Eigen::Vector3d(0.5 * gear.face_width, 0.0, 0.0);
      c.length = s.length + 0.5 * (gear.face_width + pinion.face_width);
    } else {
      c.start = gear.centre;
      c.length = s.length;
    }
    c.outer_radius = lumped::radius(s);
    c.inner_radius = 0.5 * s.bore_diameter;
    c.material = s.material.value_or(scene.material);
    layout.shafts.push_back(c);
  }
  return layout;
}

}  // namespace gearvib::fem
