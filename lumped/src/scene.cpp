#include "gearvib/lumped/scene.hpp"

#include "gearvib/core/format.hpp"

#include <charconv>
#include <cmath>
#include <set>

namespace gearvib::lumped {

using io::format_number;

namespace {

/// Collects every violated rule, one per key path, in the order of the checks. A check that
/// needs earlier ones to have passed (a bore against the rim it must lie inside) guards itself
/// with count().
class Checker {
 public:
  bool failed() const { return !issues_.empty(); }
  std::size_t count() const { return issues_.size(); }
  std::vector<ValidationIssue> issues() const { return issues_; }

  void fail(const std::string& path, const std::string& sentence) {
    for (const auto& i : issues_)
      if (i.key_path == path) return;
    issues_.push_back(ValidationIssue{path, sentence});
  }
  void fail_value(const std::string& path, double value, const std::string& rule) {
    fail(path, path + " = " + format_number(value) + ": " + rule);
  }

  /// value finite and > 0
  void positive(const std::string& path, double value, const std::string& unit) {
    if (!std::isfinite(value))
      fail_value(path, value, "must be a finite number");
    else if (!(value > 0.0))
      fail_value(path, value, "must be greater than 0" + unit);
  }
  /// value finite and ≥ 0
  void non_negative(const std::string& path, double value, const std::string& unit) {
    if (!std::isfinite(value))
      fail_value(path, value, "must be a finite number");
    else if (value < 0.0)
      fail_value(path, value, "must not be negative" + unit);
  }
  /// value finite and in the open interval (lo, hi)
  void open_interval(const std::string& path, double value, double lo, double hi,
                     const std::string& unit) {
    if (!std::isfinite(value))
      fail_value(path, value, "must be a finite number");
    else if (!(value > lo && value < hi))
      fail_value(path, value,
                 "must lie in (" + format_number(lo) + ", " + format_number(hi) + ")" + unit);
  }
  void finite(const std::string& path, double value) {
    if (!std::isfinite(value)) fail_value(path, value, "must be a finite number");
  }

 private:
  std::vector<ValidationIssue> issues_;
};

void check_material(Checker& c, const std::string& path, const Material& m) {
  c.positive(path + ".youngs_modulus", m.youngs_modulus, " Pa");
  c.open_interval(path + ".poisson_ratio", m.poisson_ratio, -1.0, 0.5, "");
  c.positive(path + ".density", m.density, " kg/m^3");
}

void check_rotor(Checker& c, const std::string& path, const Rotor& r) {
  c.positive(path + ".inertia", r.inertia,
             " kg m^2 (a massless coordinate has no natural frequency)");
  c.non_negative(path + ".torsional_stiffness", r.torsional_stiffness, " N m/rad");
}

void check_body(Checker& c, const std::string& path, const GearBody& b,
                std::optional<double> shaft_radius, const std::string& shaft_path) {
  const std::size_t before = c.count();
  if (b.teeth < 1)
    c.fail(path + ".teeth", path + ".teeth = " + std::to_string(b.teeth) + ": must be at least 1");
  c.positive(path + ".pitch_radius", b.pitch_radius, " m");
  c.positive(path + ".face_width", b.face_width, " m");
  if (b.outer_radius) c.positive(path + ".outer_radius", *b.outer_radius, " m");
  if (b.bore_radius) c.non_negative(path + ".bore_radius", *b.bore_radius, " m");
  if (b.mass) c.positive(path + ".mass", *b.mass, " kg");
  if (b.inertia) {
    static const char* const axis[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      c.positive(path + ".inertia[" + std::to_string(k + 1) + "]", (*b.inertia)[k],
                 std::string(" kg m^2 (I_") + axis[k] + ")");
  }
  if (b.material) check_material(c, path + ".material", *b.material);
  c.non_negative(path + ".bearing.x", b.bearing.x, " N/m");
  c.non_negative(path + ".bearing.y", b.bearing.y, " N/m");
  c.non_negative(path + ".bearing.z", b.bearing.z, " N/m");
  c.non_negative(path + ".bearing.tilt[1]", b.bearing.tilt[0], " N m/rad");
  c.non_negative(path + ".bearing.tilt[2]", b.bearing.tilt[1], " N m/rad");
  if (c.count() > before) return;
  // Sizes a gearbox cannot have: a pitch radius of tens of metres is millimetres given as metres.
  constexpr double kLargestPitchRadius = 10.0;
  if (b.pitch_radius > kLargestPitchRadius)
    c.fail_value(path + ".pitch_radius", b.pitch_radius,
                 "must be at most " + format_number(kLargestPitchRadius) + " m (lengths are in metres: " +
                     format_number(b.pitch_radius) + " mm is " + format_number(b.pitch_radius / 1000.0) + " m)");
  // The teeth, where the mesh acts, stand on the root circle r (1 - 2.5 / z) of a standard
  // tooth (dedendum 1.25 modules, module 2r / z): a disc that ends inside it carries no teeth.
  const double root = b.pitch_radius * (1.0 - 2.5 / b.teeth);
  if (b.outer_radius && *b.outer_radius < root * (1.0 - 1e-9))
    c.fail_value(path + ".outer_radius", *b.outer_radius,
                 "must reach the root circle " + io::format("%.4g", root) + " m of the pitch radius " + format_number(b.pitch_radius) +
                     " m and " + std::to_string(b.teeth) + " teeth (the teeth, where the mesh acts, stand on it)");
  if (c.count() > before) return;
  // The disc must have material between its bore and its rim, unless the user gave both its
  // mass and its inertia (then the disc dimensions are not used for them).
  if (b.mass && b.inertia) return;
  const double outer = b.outer_radius.value_or(b.pitch_radius);
  if (b.bore_radius) {
    if (!(*b.bore_radius < outer))
      c.fail_value(path + ".bore_radius", *b.bore_radius,
                   "must be smaller than the outer radius " + format_number(outer) + " m");
  } else if (shaft_radius && !(*shaft_radius < outer)) {
    c.fail(path, path + ": the radius " + format_number(*shaft_radius) + " m of " + shaft_path +
                     " must be smaller than the body's outer radius " + format_number(outer) +
                     " m (give bore_radius, outer_radius, or mass and inertia)");
  }
}

}  // namespace

static void check_fem(Checker& c, const FemSettings& f) {
  if (f.order != 1 && f.order != 2)
    c.fail("fem.order", "fem.order = " + std::to_string(f.order) + ": must be 1 or 2");
  if (f.element_size) c.positive("fem.element_size", *f.element_size, " m");
  constexpr int kMaxCurvature = 360;
  if (f.curvature_elements < 6 || f.curvature_elements > kMaxCurvature)
    c.fail("fem.curvature_elements", "fem.curvature_elements = " +
                                         std::to_string(f.curvature_elements) + ": must lie in 6..." +
                                         std::to_string(kMaxCurvature));
  constexpr int kMaxModes = 2000;
  if (f.modes < 1 || f.modes > kMaxModes)
    c.fail("fem.modes", "fem.modes = " + std::to_string(f.modes) + ": must lie in 1..." +
                            std::to_string(kMaxModes));
  if (f.mesh_file && f.mesh_file->empty()) c.fail("fem.mesh_file", "fem.mesh_file = \"\": must name a file");
  c.positive("fem.patch_pitches", f.patch_pitches, " base pitches");
  if (f.hub_radius) c.positive("fem.hub_radius", *f.hub_radius, " m");
  if (!(f.corner_refinement > 0.0 && f.corner_refinement <= 1.0))
    c.fail_value("fem.corner_refinement", f.corner_refinement,
                 "must lie in (0, 1]: the element size at the shaft-disc corners as a fraction of fem.element_size (1 grades nothing)");
}

std::optional<ValidationIssue> first_validation_issue(const Scene& scene) {
  const auto all = validation_issues(scene);
  if (all.empty()) return std::nullopt;
  return all.front();
}

std::vector<ValidationIssue> validation_issues(const Scene& scene) {
  Checker c;
  check_material(c, "material", scene.material);
  check_fem(c, scene.fem);
  if (scene.material_only) return c.issues();
  if (scene.meshes.empty()) c.fail("mesh", "mesh: required key is missing (at least one [[mesh]] table)");
  check_rotor(c, "engine", scene.engine);
  check_rotor(c, "load", scene.load);

  const int n = scene.n_meshes();
  constexpr int kMaxMeshes = 200;
  if (n < 1) c.fail("mesh", "mesh: at least one [[mesh]] is required");
  if (n > kMaxMeshes)
    c.fail("mesh", "mesh: " + std::to_string(n) + " meshes given: at most " +
                       std::to_string(kMaxMeshes) + " are supported");
  if (c.failed()) return c.issues();
  if (static_cast<int>(scene.countershafts.size()) != n - 1)
    c.fail("countershaft", "countershaft: " + std::to_string(scene.countershafts.size()) +
                               " [[countershaft]] given for " + std::to_string(n) +
                               (n == 1 ? " mesh" : " meshes") +
                               ": must be n - 1 = " + std::to_string(n - 1));
  if (c.failed()) return c.issues();

  for (int i = 0; i < n; ++i) {
    const GearPair& m = scene.meshes[i];
    const std::string p = "mesh[" + std::to_string(i + 1) + "]";
    c.finite(p + ".position_angle", m.position_angle);
    if (i == 0 && m.position_angle != 0.0)
      c.fail_value(p + ".position_angle", m.position_angle,
                   "must be 0 on mesh 1 (its pinion-to-gear line defines the Y axis)");
    c.open_interval(p + ".pressure_angle", m.pressure_angle, 0.0, 90.0, " degrees");
    c.open_interval(p + ".helix_angle", m.helix_angle, -90.0, 90.0, " degrees");
    c.positive(p + ".stiffness", m.stiffness, " N/m");
    // Pinion i sits on counter-shaft i-1 (i > 1), gear i on counter-shaft i (i < n).
    std::optional<double> pinion_shaft, gear_shaft;
    if (i > 0) pinion_shaft = radius(scene.countershafts[i - 1]);
    if (i < n - 1) gear_shaft = radius(scene.countershafts[i]);
    check_body(c, p + ".pinion", m.pinion, pinion_shaft, "countershaft[" + std::to_string(i) + "]");
    check_body(c, p + ".gear", m.gear, gear_shaft, "countershaft[" + std::to_string(i + 1) + "]");
    std::set<int> seen;
    for (std::size_t k = 0; k < m.transmission_error.size(); ++k) {
      const auto& e = m.transmission_error[k];
      const std::string q = p + ".transmission_error[" + std::to_string(k + 1) + "]";
      constexpr int kMaxHarmonic = 1000;
      if (e.harmonic < 1 || e.harmonic > kMaxHarmonic)
        c.fail(q + ".harmonic", q + ".harmonic = " + std::to_string(e.harmonic) +
                                    ": must lie in 1..." + std::to_string(kMaxHarmonic));
      else if (!seen.insert(e.harmonic).second)
        c.fail(q + ".harmonic", q + ".harmonic = " + std::to_string(e.harmonic) +
                                    ": this harmonic is already given for " + p);
      c.non_negative(q + ".amplitude", e.amplitude, " m");
      c.finite(q + ".phase", e.phase);
    }
  }
  for (std::size_t i = 0; i < scene.countershafts.size(); ++i) {
    const Countershaft& s = scene.countershafts[i];
    const std::string p = "countershaft[" + std::to_string(i + 1) + "]";
    const std::size_t before = c.count();
    c.positive(p + ".length", s.length, " m");
    c.positive(p + ".diameter", s.diameter, " m");
    c.non_negative(p + ".bore_diameter", s.bore_diameter, " m");
    if (c.count() == before && !(s.bore_diameter < s.diameter))
      c.fail_value(p + ".bore_diameter", s.bore_diameter,
                   "must be smaller than the diameter " + format_number(s.diameter) + " m");
    constexpr int kMaxElements = 1000;
    if (s.elements < 1 || s.elements > kMaxElements)
      c.fail(p + ".elements", p + ".elements = " + std::to_string(s.elements) + ": must lie in 1..." +
                                  std::to_string(kMaxElements));
    else if (s.model == ShaftModel::rigid && s.elements != 1)
      c.fail(p + ".elements", p + ".elements = " + std::to_string(s.elements) +
                                  ": a rigid counter-shaft has no elements (use model = \"timoshenko\")");
    if (s.material) check_material(c, p + ".material", *s.material);
  }
  if (scene.modal_ratio) {
    const double z = *scene.modal_ratio;
    if (!std::isfinite(z) || z < 0.0 || z >= 1.0)
      c.fail_value("damping.modal_ratio", z, "must lie in [0, 1)");
  }
  if (scene.input_speed_rpm) c.positive("operating.input_speed_rpm", *scene.input_speed_rpm, " rpm");
  return c.issues();
}

std::vector<ValidationIssue> plausibility_issues(const Scene& scene) {
  std::vector<ValidationIssue> issues;
  for (int i = 0; i < scene.n_meshes(); ++i) {
    const GearPair& m = scene.meshes[static_cast<std::size_t>(i)];
    // Two gears mesh only with one module: r_p / z_p = r_g / z_g on the operating pitch circles.
    const double mp = 2.0 * m.pinion.pitch_radius / m.pinion.teeth, mg = 2.0 * m.gear.pitch_radius / m.gear.teeth;
    if (std::abs(mp - mg) > 0.01 * std::max(mp, mg)) {
      const std::string p = "mesh[" + std::to_string(i + 1) + "]";
      issues.push_back({p + ".gear.pitch_radius",
                        p + ": the pinion's " + std::to_string(m.pinion.teeth) + " teeth on pitch_radius " +
                            format_number(m.pinion.pitch_radius) + " m (module " + io::format("%.4g", 1e3 * mp) +
                            " mm) and the gear's " + std::to_string(m.gear.teeth) + " on " + format_number(m.gear.pitch_radius) +
                            " m (module " + io::format("%.4g", 1e3 * mg) +
                            " mm) cannot mesh: a pair has one module, so its pitch radii stand in the ratio of its teeth (the gear's " +
                            io::format("%.4g", m.pinion.pitch_radius * m.gear.teeth / m.pinion.teeth) +
                            " m for these teeth); the mesh frequencies follow the teeth, the model the radii"});
    }
  }
  return issues;
}

std::string validation_error(const Scene& scene) {
  const auto issue = first_validation_issue(scene);
  return issue ? issue->sentence : std::string();
}

}  // namespace gearvib::lumped

namespace gearvib::lumped {

Scene with_shaft_model(Scene scene, ShaftModel model) {
  for (auto& shaft : scene.countershafts) {
    shaft.model = model;
    if (model == ShaftModel::rigid) shaft.elements = 1;
  }
  return scene;
}

}  // namespace gearvib::lumped
